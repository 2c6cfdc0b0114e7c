// The Pinocchio timing reference of `sea bench --pinocchio BIN`.
//
//   bench MODEL.urdf [ITERS] [--floating]
//
// Loads MODEL.urdf into Pinocchio (with --floating: under a free-flyer root joint, so that
// nq = nv + 1) and times eight of its rigid-body algorithms on it. Prints
//
//   model MODEL.urdf [(floating)] nq NQ nv NV njoints NJ
//   rnea NS
//   crba NS
//   gravity NS
//   nle NS
//   coriolis_matrix NS
//   aba NS
//   fk NS
//   jacobians NS
//
// where NS is the median time of one call in nanoseconds. `sea bench` (src/bin/sea/bench.rs
// reads these lines; src/bin/sea/timing.rs times sea-dynamics) runs this binary and its own
// timings on the same URDF in the same run, and reports the ratios ours / Pinocchio's. A
// ratio is only meaningful if both sides time the same thing the same way, so this file
// and timing.rs share one protocol:
//
// - 64 states (q, v, a), used in turn call after call. One state repeated would let the
//   branch predictor and the data caches learn it; 64 states of these robots are a few tens
//   of kilobytes, so they still stay in cache and the timing is of the algorithm.
// - q is drawn by Pinocchio's randomConfiguration between the bounds -1 and 1: each angle
//   or position coordinate uniform in [-1, 1], a continuous joint's (cos, sin) and the free
//   flyer's quaternion a random unit element, the free flyer's position in [-1, 1]^3.
//   v and a are uniform in [-1, 1] (Eigen's Random); a is also the torque given to aba.
//   std::srand(1) first, so every run times the same states.
// - 25 batches of ITERS calls (default 20000), each batch's mean time per call, and the
//   median batch reported: on a machine shared with other jobs, the batches they disturb
//   fall on one side of the median instead of into the result. There is no separate
//   warm-up: the first, cold batch is one of the 25 and the median passes over it.
// - A result of every call (one entry of it) is summed into a sink that is printed to
//   stderr at the end, so that no call can be optimised away.
// - crba and aba run in Pinocchio's WORLD convention (its default is LOCAL): the figures
//   the project has compared against were measured in WORLD, and the convention stays so
//   that older and newer ratios remain comparable. crba fills the upper triangle of M.
// - fk is forwardKinematics on q alone (the joint placements, no velocities); jacobians is
//   computeJointJacobians, which does its own kinematics pass.
//
// Pinocchio's algorithms are templates; build.sh compiles them from its headers into this
// binary with -O3 -DNDEBUG (it leaves out PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, which
// would send the calls to the wheel's precompiled library instead). Only the URDF parser
// comes from the wheel's libraries.

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

constexpr int kStates = 64;
constexpr int kBatches = 25;
constexpr long kDefaultIters = 20000;

struct Options {
  std::string urdf;
  long iters = kDefaultIters;
  bool floating = false;
};

// The command line, or false (after a message on stderr) if it is not `MODEL [ITERS]
// [--floating]` with ITERS a positive whole number.
bool parse_options(int argc, char** argv, Options& options) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL.urdf [ITERS] [--floating]\n", argv[0]);
    return false;
  }
  options.urdf = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--floating") {
      options.floating = true;
      continue;
    }
    char* end = nullptr;
    const long iters = std::strtol(arg.c_str(), &end, 10);
    if (arg.empty() || *end != '\0' || iters <= 0) {
      std::fprintf(stderr, "%s: not a number of iterations nor --floating: '%s'\n", argv[0],
                   arg.c_str());
      return false;
    }
    options.iters = iters;
  }
  return true;
}

// The timed inputs, kStates of each.
struct States {
  std::vector<Eigen::VectorXd> q, v, a;
};

States draw_states(const pinocchio::Model& model) {
  std::srand(1);
  const Eigen::VectorXd lower = -Eigen::VectorXd::Ones(model.nq);
  const Eigen::VectorXd upper = Eigen::VectorXd::Ones(model.nq);
  States states;
  for (int k = 0; k < kStates; ++k) {
    states.q.push_back(pinocchio::randomConfiguration(model, lower, upper));
    states.v.push_back(Eigen::VectorXd::Random(model.nv));
    states.a.push_back(Eigen::VectorXd::Random(model.nv));
  }
  return states;
}

// The median over kBatches batches of the mean time of one `call(k)` [ns], where a batch
// is `iters` calls with k = 0, 1, ..., kStates - 1, 0, 1, ...
template <class Call>
double median_ns_per_call(long iters, Call&& call) {
  std::array<double, kBatches> per_call{};
  for (double& batch : per_call) {
    const auto start = std::chrono::steady_clock::now();
    for (long i = 0; i < iters; ++i) call(static_cast<int>(i % kStates));
    const std::chrono::duration<double, std::nano> elapsed =
        std::chrono::steady_clock::now() - start;
    batch = elapsed.count() / static_cast<double>(iters);
  }
  std::sort(per_call.begin(), per_call.end());
  return per_call[kBatches / 2];
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!parse_options(argc, argv, options)) return 2;

  pinocchio::Model model;
  try {
    if (options.floating) {
      pinocchio::urdf::buildModel(options.urdf, pinocchio::JointModelFreeFlyer(), model);
    } else {
      pinocchio::urdf::buildModel(options.urdf, model);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: cannot load '%s': %s\n", argv[0], options.urdf.c_str(),
                 e.what());
    return 1;
  }
  if (model.nv == 0) {
    std::fprintf(stderr, "%s: '%s' has no movable joint\n", argv[0], options.urdf.c_str());
    return 1;
  }
  pinocchio::Data data(model);
  const States s = draw_states(model);

  std::printf("model %s%s nq %d nv %d njoints %d\n", options.urdf.c_str(),
              options.floating ? " (floating)" : "", static_cast<int>(model.nq),
              static_cast<int>(model.nv), static_cast<int>(model.njoints));
  double sink = 0.0;
  const auto report = [&](const char* name, auto&& call) {
    std::printf("%s %.1f\n", name, median_ns_per_call(options.iters, call));
    std::fflush(stdout);
  };
  using pinocchio::Convention;
  report("rnea", [&](int k) {
    sink += pinocchio::rnea(model, data, s.q[k], s.v[k], s.a[k])[0];
  });
  report("crba", [&](int k) {
    sink += pinocchio::crba(model, data, s.q[k], Convention::WORLD)(0, 0);
  });
  report("gravity", [&](int k) {
    sink += pinocchio::computeGeneralizedGravity(model, data, s.q[k])[0];
  });
  report("nle", [&](int k) {
    sink += pinocchio::nonLinearEffects(model, data, s.q[k], s.v[k])[0];
  });
  report("coriolis_matrix", [&](int k) {
    sink += pinocchio::computeCoriolisMatrix(model, data, s.q[k], s.v[k])(0, 0);
  });
  report("aba", [&](int k) {
    sink += pinocchio::aba(model, data, s.q[k], s.v[k], s.a[k], Convention::WORLD)[0];
  });
  report("fk", [&](int k) {
    pinocchio::forwardKinematics(model, data, s.q[k]);
    sink += data.oMi[1].translation()[0];
  });
  report("jacobians", [&](int k) {
    sink += pinocchio::computeJointJacobians(model, data, s.q[k])(0, 0);
  });
  std::fprintf(stderr, "sink %g\n", sink);
  return 0;
}
