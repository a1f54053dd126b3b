#include "rrr/stream/stream_simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <unistd.h>

#include "rrr/core/error.h"
#include "rrr/core/split_mix64.h"
#include "rrr/geometry/rotation.h"
#include "rrr/stream/stream_backend.h"

namespace rrr {
namespace {

// One generator per edge (SplitMix64, rrr/core/split_mix64.h) keeps every draw a function of (seed, i, j).
class Random : public SplitMix64 {
 public:
  using SplitMix64::SplitMix64;
  using SplitMix64::Uniform;
  double Normal() {
    const double u1 = std::max(Uniform(), 1e-300), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  Eigen::Vector3d Normal3() { return Eigen::Vector3d(Normal(), Normal(), Normal()); }
  Eigen::Vector3d UnitVector() { return Normal3().normalized(); }
};

uint64_t Mix(uint64_t a, uint64_t b) {
  Random r(a * 0x100000001B3ull ^ (b + 0x9E3779B97F4A7C15ull));
  return r.Next();
}

std::size_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return pages_resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

constexpr uint64_t kEdgeStream = 1, kDistractorStream = 2, kTokenStream = 3, kScheduleStream = 4;

class Simulator {
 public:
  Simulator(const Trajectory& gt, const SimulatorOptions& o) : gt_(gt), o_(o) {
    std::vector<double> steps;
    for (std::size_t k = 1; k < gt.size(); ++k) {
      steps.push_back((gt.world_from_cam[k].translation() - gt.world_from_cam[k - 1].translation()).norm());
    }
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    step_ = std::max(steps[steps.size() / 2], 1e-9);
    cam_from_world_.reserve(gt.size());
    for (const Rigid3& p : gt.world_from_cam) cam_from_world_.push_back(p.Inverse());
    // Random Fourier feature frequencies and phases over the 12-d pose coordinate.
    Random r(Mix(o.seed, kTokenStream));
    w_.resize(o.token_dim, 12);
    b_.resize(o.token_dim);
    for (int k = 0; k < o.token_dim; ++k) {
      for (int d = 0; d < 12; ++d) w_(k, d) = r.Normal();
      b_[k] = r.Uniform(0.0, 2.0 * M_PI);
    }
  }

  double step() const { return step_; }

  double ViewDistance(int64_t i, int64_t j) const {
    const Rigid3& a = gt_.world_from_cam[i];
    const Rigid3& b = gt_.world_from_cam[j];
    return (a.translation() - b.translation()).norm() / (o_.view_scale_steps * step_) +
           DegreesFromRadians(RotationDistance(a.rotation(), b.rotation())) / o_.view_scale_deg;
  }

  // Edge between real frames i -> j (indices into the trajectory), translation times `scale`.
  PairEdge RealEdge(int64_t i, int64_t j, double scale) const {
    Random r(Mix(Mix(o_.seed, kEdgeStream), static_cast<uint64_t>(i) * 1000003ull + static_cast<uint64_t>(j)));
    const Rigid3 truth = cam_from_world_[j] * gt_.world_from_cam[i];
    const double v = ViewDistance(i, j);
    const double growth = 1.0 + std::min(v, o_.max_noise_growth);
    const double lift = o_.logit_near - (o_.logit_near - o_.logit_far) * std::min(1.0, v);
    PairEdge e;
    e.rotation_logit = lift + o_.logit_noise * r.Normal();
    e.translation_logit = lift + o_.logit_noise * r.Normal();
    Eigen::Matrix3d rotation =
        MatrixFromAxisAngle(RadiansFromDegrees(o_.rotation_noise_deg * growth) * r.Normal3()) * truth.rotation();
    const double t_scale = truth.translation().norm() + step_;
    Eigen::Vector3d translation = truth.translation() + o_.translation_noise * t_scale * growth * r.Normal3();
    if (r.Uniform() < o_.corrupt_fraction) {
      const double kind = r.Uniform();
      if (kind < 2.0 / 3.0) {  // rotation corrupted (alone or with translation)
        rotation = MatrixFromAxisAngle(RadiansFromDegrees(r.Uniform(5.0, o_.corrupt_rotation_deg)) * r.UnitVector()) *
                   truth.rotation();
        e.rotation_logit = o_.logit_corrupt + o_.logit_noise * r.Normal();
      }
      if (kind >= 1.0 / 3.0) {  // translation corrupted (alone or with rotation)
        translation = truth.translation() + r.Uniform(0.5, 2.0) * t_scale * r.UnitVector();
        e.translation_logit = o_.logit_corrupt + o_.logit_noise * r.Normal();
      }
    }
    e.target_from_reference = Rigid3(rotation, scale * translation);
    return e;
  }

  PairEdge DistractorEdge(int64_t stream_id, int64_t reference) const {
    Random r(Mix(Mix(o_.seed, kDistractorStream), static_cast<uint64_t>(stream_id) * 1000003ull + reference));
    PairEdge e;
    e.target_from_reference = Rigid3(MatrixFromAxisAngle(r.Uniform(0.0, M_PI) * r.UnitVector()),
                                     r.Uniform(1.0, 20.0) * step_ * r.UnitVector());
    e.rotation_logit = o_.logit_distractor + o_.logit_noise * r.Normal();
    e.translation_logit = o_.logit_distractor + o_.logit_noise * r.Normal();
    return e;
  }

  std::vector<double> RealToken(int64_t i) const {
    const Rigid3& p = gt_.world_from_cam[i];
    Eigen::Matrix<double, 12, 1> u;
    u.head<3>() = p.translation() / (o_.token_scale_steps * step_);
    const double rs = 1.0 / (std::sqrt(2.0) * RadiansFromDegrees(o_.token_scale_deg));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) u[3 + 3 * r + c] = p.rotation()(r, c) * rs;
    const Eigen::VectorXd phase = w_ * u + b_;
    std::vector<double> token(o_.token_dim);
    for (int k = 0; k < o_.token_dim; ++k) token[k] = std::cos(phase[k]);
    return token;
  }

  std::vector<double> DistractorToken(int64_t stream_id) const {
    Random r(Mix(Mix(o_.seed, kDistractorStream), ~static_cast<uint64_t>(stream_id)));
    std::vector<double> token(o_.token_dim);
    for (double& x : token) x = r.Normal();
    return token;
  }

 private:
  const Trajectory& gt_;
  const SimulatorOptions& o_;
  double step_ = 1.0;
  std::vector<Rigid3> cam_from_world_;
  Eigen::MatrixXd w_;
  Eigen::VectorXd b_;
};

}  // namespace

void SimulatorOptions::Visit(OptionVisitor& v) {
  v.Field("seed", seed, "random seed of every draw");
  v.Field("rotation_noise_deg", rotation_noise_deg, "clean-edge rotation sigma per axis at view distance 0 (deg)");
  v.Field("translation_noise", translation_noise, "clean-edge translation sigma per axis, relative to |t| + step");
  v.Field("corrupt_fraction", corrupt_fraction, "share of corrupted low-confidence edges");
  v.Field("corrupt_rotation_deg", corrupt_rotation_deg, "largest rotation error of a corrupted edge (deg)");
  v.Field("distractor_fraction", distractor_fraction, "chance of an off-scene burst before a real frame");
  v.Field("max_distractor_burst", max_distractor_burst, "longest burst of off-scene frames");
  v.Field("max_noise_growth", max_noise_growth, "noise grows as 1 + min(v, this) with the view distance v");
  v.Field("logit_near", logit_near, "logit at view distance 0");
  v.Field("logit_far", logit_far, "logit at view distance >= 1");
  v.Field("logit_noise", logit_noise, "sigma of the logit noise");
  v.Field("logit_corrupt", logit_corrupt, "mean logit of a corrupted component");
  v.Field("logit_distractor", logit_distractor, "mean logit of an edge into an off-scene frame");
  v.Field("view_scale_steps", view_scale_steps, "median steps of translation for view distance 1");
  v.Field("view_scale_deg", view_scale_deg, "degrees of rotation for view distance 1");
  v.Field("token_dim", token_dim, "synthetic token length");
  v.Field("token_scale_steps", token_scale_steps, "median steps of translation for token distance 1");
  v.Field("token_scale_deg", token_scale_deg, "degrees of rotation for token distance 1");
  v.Field("scale_jitter", scale_jitter, "sigma of the log scale of each new segment");
}

void SimulatorOptions::Check() const {
  RequireOption(rotation_noise_deg >= 0.0, "sim.rotation_noise_deg", "must be >= 0", "a number >= 0");
  RequireOption(translation_noise >= 0.0, "sim.translation_noise", "must be >= 0", "a number >= 0");
  RequireOption(corrupt_fraction >= 0.0 && corrupt_fraction <= 1.0, "sim.corrupt_fraction", "out of range", "[0, 1]");
  RequireOption(corrupt_rotation_deg >= 5.0 && corrupt_rotation_deg <= 180.0, "sim.corrupt_rotation_deg",
                "out of range", "[5, 180]");
  RequireOption(distractor_fraction >= 0.0 && distractor_fraction <= 1.0, "sim.distractor_fraction", "out of range",
                "[0, 1]");
  RequireOption(max_distractor_burst >= 1, "sim.max_distractor_burst", "must be >= 1", "an integer >= 1");
  RequireOption(max_noise_growth >= 0.0, "sim.max_noise_growth", "must be >= 0", "a number >= 0");
  RequireOption(logit_noise >= 0.0, "sim.logit_noise", "must be >= 0", "a number >= 0");
  RequireOption(view_scale_steps > 0.0 && view_scale_deg > 0.0, "sim.view_scale_steps", "must be positive",
                "view_scale_steps and view_scale_deg > 0");
  RequireOption(token_dim >= 2, "sim.token_dim", "must be >= 2", "an integer >= 2");
  RequireOption(token_scale_steps > 0.0 && token_scale_deg > 0.0, "sim.token_scale_steps", "must be positive",
                "token_scale_steps and token_scale_deg > 0");
  RequireOption(scale_jitter >= 0.0, "sim.scale_jitter", "must be >= 0", "a number >= 0");
}

SimulationResult SimulateStream(const Trajectory& ground_truth, const StreamOptions& stream_options,
                                const SimulatorOptions& options, int64_t memory_sample_every) {
  options.Check();
  stream_options.Check();
  if (ground_truth.size() < 2) {
    throw InputError("ground truth", "", "fewer than 2 poses", "a trajectory of at least 2 poses");
  }
  const Simulator sim(ground_truth, options);
  StreamBackend backend(stream_options);
  Random schedule(Mix(options.seed, kScheduleStream));
  SimulationResult result;
  result.ground_truth = ground_truth;
  // Stream ids: real frame k and distractors interleaved; map stream id -> real index (-1 = distractor).
  std::vector<int64_t> real_of_cache_id;  // indexed by stream id (kept small: ids increase by one)
  double segment_scale = 1.0;
  Random scales(Mix(options.seed, 5));
  int64_t stream_id = 0;
  const auto start = std::chrono::steady_clock::now();
  auto real_index = [&](int64_t id) { return real_of_cache_id[id]; };

  auto push = [&](int64_t real, const std::vector<double>& token) {
    std::vector<PairEdge> edges;
    for (int64_t ref : backend.Context()) {
      // An off-scene frame on either side of the pair gives a random, low-confidence edge (presets
      // without the gate accept distractors, which then serve as references).
      const bool off_scene = real < 0 || real_index(ref) < 0;
      PairEdge e = off_scene ? sim.DistractorEdge(stream_id, ref) : sim.RealEdge(real_index(ref), real, segment_scale);
      e.reference = ref;
      edges.push_back(e);
    }
    real_of_cache_id.push_back(real);
    const FrameResult r = backend.PushFrame(stream_id, token, edges);
    ++stream_id;
    if (real >= 0) {
      ++result.real_frames;
      if (r.accepted) {
        ++result.accepted_real;
        result.estimate.Append(ground_truth.timestamps[real], r.world_from_cam);
      }
    } else {
      ++result.distractors;
      result.rejected_distractors += r.accepted ? 0 : 1;
    }
    if (r.reset != ResetReason::kNone) {
      // The network restarts at a new scale; the bridge replay's edges let the back-end recover it.
      segment_scale = std::exp(options.scale_jitter * scales.Normal());
      std::vector<BridgeEdge> replay;
      for (std::size_t a = 0; a < r.bridge.size(); ++a) {
        for (std::size_t b = a + 1; b < r.bridge.size(); ++b) {
          const int64_t ia = real_index(r.bridge[a]), ib = real_index(r.bridge[b]);
          if (ia < 0 || ib < 0) continue;
          PairEdge e = sim.RealEdge(ia, ib, segment_scale);
          e.reference = r.bridge[a];
          replay.push_back({r.bridge[b], e});
        }
      }
      backend.CompleteReset(replay);
    }
    if (memory_sample_every > 0 && stream_id % memory_sample_every == 0) {
      result.memory.push_back({stream_id, backend.MemoryBytes(), ResidentBytes()});
    }
  };

  for (int64_t k = 0; k < static_cast<int64_t>(ground_truth.size()); ++k) {
    if (k > 0 && schedule.Uniform() < options.distractor_fraction) {
      const int burst = 1 + static_cast<int>(schedule.Uniform() * options.max_distractor_burst);
      for (int d = 0; d < std::min(burst, options.max_distractor_burst); ++d) push(-1, sim.DistractorToken(stream_id));
    }
    push(k, sim.RealToken(k));
  }
  const StreamSummary summary = backend.Finish();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.peak_context = summary.peak_context;
  result.keyframe_admissions = summary.keyframe_admissions;
  result.final_bank_size = static_cast<int64_t>(backend.KeyframeIds().size());
  result.resets = summary.resets;
  result.stream_frames = stream_id;

  // Naive chaining of consecutive real-frame edges at the first segment's scale.
  Rigid3 cam_from_world;
  result.chain.Append(ground_truth.timestamps[0], cam_from_world.Inverse());
  for (int64_t k = 1; k < static_cast<int64_t>(ground_truth.size()); ++k) {
    cam_from_world = sim.RealEdge(k - 1, k, 1.0).target_from_reference * cam_from_world;
    result.chain.Append(ground_truth.timestamps[k], cam_from_world.Inverse());
  }
  return result;
}

}  // namespace rrr
