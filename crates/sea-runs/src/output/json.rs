//! JSON that never turns a number into `null`: serde_json writes NaN and ±∞ as `null`,
//! which a reader cannot tell from "no value". [`to_json`] refuses them, naming where they
//! are (`metrics.torque_rms_error`, `cases[2].path[0]`).

use serde::ser::{self, Serialize};
use std::fmt;

/// A non-finite number in a value to be written as JSON.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{path} is {value}: a non-finite number has no JSON form (it would be written as null)")]
pub struct NonFiniteNumber {
    /// Where it is, as `field.sub[index]`.
    pub path: String,
    /// The number.
    pub value: f64,
}

/// `value` as pretty-printed JSON, or the first non-finite number in it.
pub fn to_json(value: &impl Serialize) -> Result<String, NonFiniteNumber> {
    let mut audit = Audit::default();
    if let Err(Found(e)) = value.serialize(&mut audit) {
        return Err(e);
    }
    Ok(serde_json::to_string_pretty(value).expect("a value that serializes to JSON"))
}

/// Walks a value as a serializer, keeping the path to the current element.
#[derive(Default)]
struct Audit {
    path: Vec<String>,
}

/// The audit's error: the number found.
#[derive(Debug)]
struct Found(NonFiniteNumber);

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for Found {}

impl ser::Error for Found {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        // Only the audit's own error is raised; a serializer error of the value itself
        // surfaces again when serde_json writes it.
        Found(NonFiniteNumber {
            path: msg.to_string(),
            value: f64::NAN,
        })
    }
}

impl Audit {
    fn float(&self, value: f64) -> Result<(), Found> {
        if value.is_finite() {
            return Ok(());
        }
        let mut path = String::new();
        for p in &self.path {
            if !(p.starts_with('[') || path.is_empty()) {
                path.push('.');
            }
            path.push_str(p);
        }
        Err(Found(NonFiniteNumber {
            path: if path.is_empty() {
                "the value".into()
            } else {
                path
            },
            value,
        }))
    }

    fn nested<T: Serialize + ?Sized>(&mut self, key: String, value: &T) -> Result<(), Found> {
        self.path.push(key);
        let result = value.serialize(&mut *self);
        self.path.pop();
        result
    }
}

/// Elements of sequences, tuples, maps and structs, each under its index or key.
struct Compound<'a> {
    audit: &'a mut Audit,
    index: usize,
}

macro_rules! ok {
    ($($name:ident: $t:ty),*) => {$(
        fn $name(self, _: $t) -> Result<(), Found> { Ok(()) }
    )*};
}

impl<'a> ser::Serializer for &'a mut Audit {
    type Ok = ();
    type Error = Found;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    ok!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_char: char, serialize_str: &str,
        serialize_bytes: &[u8], serialize_unit_struct: &'static str);

    fn serialize_f32(self, v: f32) -> Result<(), Found> {
        self.float(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), Found> {
        self.float(v)
    }
    fn serialize_none(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        self.nested(variant.to_string(), value)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Found> {
        Ok(Compound {
            audit: self,
            index: 0,
        })
    }
    fn serialize_tuple(self, _: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(None)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(None)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Found> {
        self.serialize_seq(None)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, Found> {
        self.serialize_seq(None)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(None)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Found> {
        self.serialize_seq(None)
    }
}

impl Compound<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        let key = format!("[{}]", self.index);
        self.index += 1;
        self.audit.nested(key, value)
    }
}

impl ser::SerializeSeq for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.element(value)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeTuple for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.element(value)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.element(value)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeTupleVariant for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.element(value)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Found> {
        // The key names the next value (JSON keys are strings; others get their index).
        let name = serde_json::to_value(key)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_else(|| format!("[{}]", self.index));
        self.audit.path.push(name);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.index += 1;
        let result = value.serialize(&mut *self.audit);
        self.audit.path.pop();
        result
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        self.audit.nested(key.to_string(), value)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        self.audit.nested(key.to_string(), value)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    #[derive(serde::Serialize)]
    struct Case {
        rms: f64,
        per_joint: Vec<f64>,
        rebound: Option<f64>,
    }

    /// Finite numbers and absent options pass (and give serde_json's text); a NaN or an
    /// infinity anywhere is an error naming its path, not a `null`.
    #[test]
    fn non_finite_numbers_are_named_not_nulled() {
        let good = Case {
            rms: 1.5,
            per_joint: vec![1.0, 2.0],
            rebound: None,
        };
        let text = to_json(&good).unwrap();
        assert_eq!(text, serde_json::to_string_pretty(&good).unwrap());
        let mut cases = BTreeMap::new();
        cases.insert(
            "damped",
            Case {
                rms: 1.0,
                per_joint: vec![1.0, f64::NAN],
                rebound: Some(0.1),
            },
        );
        let e = to_json(&cases).unwrap_err();
        assert_eq!(e.path, "damped.per_joint[1]");
        assert!(e.value.is_nan());
        let e = to_json(&Case {
            rms: f64::INFINITY,
            per_joint: vec![],
            rebound: None,
        })
        .unwrap_err();
        assert_eq!(e.path, "rms");
        assert!(to_json(&f64::NEG_INFINITY)
            .unwrap_err()
            .to_string()
            .contains("the value is -inf"));
    }
}
