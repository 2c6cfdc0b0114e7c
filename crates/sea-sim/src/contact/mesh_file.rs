//! Reading a collision mesh file, with binary STL recognised by its size.
//!
//! A binary STL is an 80-byte header, a little-endian u32 triangle count n and 50 bytes
//! per triangle, so exactly 84 + 50 n bytes; an ASCII STL starts with `solid`. Many
//! exporters write `solid …` into a binary file's free-form header too (the Solo-12, Bolt
//! and TIAGo Pro meshes of example-robot-data do), which mesh-loader 0.1 takes for ASCII
//! and refuses. The size test is exact for binary files and practically never true of a
//! text file, so a file that passes it is read as binary, whatever its header says.

use std::io;
use std::path::Path;

/// The meshes of the file at `path` (STL, OBJ, COLLADA, by extension, as mesh-loader
/// reads them).
pub(crate) fn load_mesh(path: &Path) -> io::Result<mesh_loader::Scene> {
    let is_stl = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
    if !is_stl {
        return mesh_loader::Loader::default().load(path);
    }
    let mut bytes = std::fs::read(path)?;
    if is_binary_stl(&bytes) {
        // The header means nothing to a binary reader; without `solid` in front,
        // mesh-loader reads the file as the binary one it is.
        bytes[..5].copy_from_slice(b"BINRY");
    }
    mesh_loader::Loader::default().load_stl_from_slice(&bytes, path)
}

/// True if `bytes` are exactly 84 + 50 n bytes long, n the triangle count at bytes 80..84.
fn is_binary_stl(bytes: &[u8]) -> bool {
    let Some(count) = bytes.get(80..84) else {
        return false;
    };
    let triangles = u32::from_le_bytes(count.try_into().expect("four bytes")) as u64;
    bytes.len() as u64 == 84 + 50 * triangles
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` copies of the triangle (0,0,0), (1,0,0), (0,1,0) as binary STL under `header`.
    fn binary_triangles(header: &[u8], n: u32) -> Vec<u8> {
        let mut out = vec![b' '; 80];
        out[..header.len()].copy_from_slice(header);
        out.extend(n.to_le_bytes());
        let floats = [
            0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0,
        ];
        for _ in 0..n {
            for x in floats {
                out.extend(x.to_le_bytes());
            }
            out.extend([0u8, 0]);
        }
        out
    }

    /// A binary STL whose header starts with `solid` is read as binary (three vertices);
    /// an ASCII STL still reads as ASCII; the size test tells them apart.
    #[test]
    fn binary_stl_with_a_solid_header_is_read_as_binary() {
        let dir = std::env::temp_dir().join(format!("sea-mesh-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let binary = dir.join("solid_header.stl");
        // As solo12's solo_foot.stl: "solid foot", spaces, 3384 triangles (0x0D38: the
        // count's bytes read '8' and '\r', a line break, to an ASCII reader).
        let bytes = binary_triangles(b"solid foot", 3384);
        assert!(is_binary_stl(&bytes));
        std::fs::write(&binary, &bytes).unwrap();
        assert!(
            mesh_loader::Loader::default().load(&binary).is_err(),
            "the upstream bug is fixed: drop this module"
        );
        let scene = load_mesh(&binary).unwrap();
        assert_eq!(scene.meshes[0].vertices.len(), 3 * 3384);
        assert_eq!(scene.meshes[0].vertices[1], [1.0, 0.0, 0.0]);
        let ascii = dir.join("ascii.stl");
        let text = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        assert!(!is_binary_stl(text.as_bytes()));
        std::fs::write(&ascii, text).unwrap();
        assert_eq!(load_mesh(&ascii).unwrap().meshes[0].vertices.len(), 3);
        std::fs::remove_dir_all(&dir).ok();
    }
}
