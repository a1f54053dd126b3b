// rrr/stream/backend_journal: encoding, reading and replaying the back-end call journal.
#include "rrr/stream/backend_journal.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include <Eigen/Core>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

// Little-endian host assumed (x86-64, aarch64), as the safetensors and npy readers do.
template <typename T>
void Put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

void PutEdge(std::string& out, const PairEdge& e) {
  Put<int64_t>(out, e.reference);
  const Eigen::Matrix3d& r = e.target_from_reference.rotation();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Put<double>(out, r(i, j));
  for (int i = 0; i < 3; ++i) Put<double>(out, e.target_from_reference.translation()[i]);
  Put<double>(out, e.rotation_logit);
  Put<double>(out, e.translation_logit);
  Put<double>(out, e.quaternion_norm);
}

class Cursor {
 public:
  Cursor(const std::string& data, size_t begin, size_t end, const std::string& source, int64_t record)
      : data_(data), at_(begin), end_(end), source_(source), record_(record) {}
  template <typename T>
  T Get(const char* what) {
    if (end_ - at_ < sizeof(T)) Fail(std::string("ends inside ") + what);
    T value;
    std::memcpy(&value, data_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  uint64_t Count(const char* what, size_t element_bytes) {
    const uint64_t n = Get<uint64_t>(what);
    if (element_bytes == 0 || n > (end_ - at_) / element_bytes)
      Fail(std::string("count of ") + what + " exceeds the record");
    return n;
  }
  PairEdge Edge() {
    PairEdge e;
    e.reference = Get<int64_t>("an edge");
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = Get<double>("an edge");
    Eigen::Vector3d t;
    for (int i = 0; i < 3; ++i) t[i] = Get<double>("an edge");
    e.target_from_reference = Rigid3(r, t);
    e.rotation_logit = Get<double>("an edge");
    e.translation_logit = Get<double>("an edge");
    e.quaternion_norm = Get<double>("an edge");
    // What the pair head can produce: a rotation (normalised from its quaternion), finite values.
    if (!e.target_from_reference.AllFinite() || !std::isfinite(e.rotation_logit) ||
        !std::isfinite(e.translation_logit) || !std::isfinite(e.quaternion_norm) || !(e.quaternion_norm > 0.0)) {
      Fail("an edge with a non-finite value or a quaternion norm that is not positive");
    }
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || r.determinant() < 0.0) {
      Fail("an edge whose rotation is not a rotation matrix");
    }
    return e;
  }
  bool done() const { return at_ == end_; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(source_, "record " + std::to_string(record_), what, "a complete back-end journal record");
  }

 private:
  const std::string& data_;
  size_t at_, end_;
  const std::string& source_;
  int64_t record_;
};

constexpr size_t kEdgeBytes = 8 + 12 * 8 + 3 * 8;

}  // namespace

std::string EncodeBackendCall(const BackendCall& call) {
  std::string payload;
  Put<uint8_t>(payload, static_cast<uint8_t>(call.kind));
  switch (call.kind) {
    case BackendCall::Kind::kPushFrame:
      Put<int64_t>(payload, call.frame);
      Put<uint64_t>(payload, call.token.size());
      for (double v : call.token) Put<double>(payload, v);
      Put<uint64_t>(payload, call.edges.size());
      for (const PairEdge& e : call.edges) PutEdge(payload, e);
      break;
    case BackendCall::Kind::kCompleteReset:
      Put<uint64_t>(payload, call.bridge_edges.size());
      for (const BridgeEdge& b : call.bridge_edges) {
        Put<int64_t>(payload, b.target);
        PutEdge(payload, b.edge);
      }
      Put<uint8_t>(payload, call.depth_scale.has_value() ? 1 : 0);
      Put<double>(payload, call.depth_scale.value_or(0.0));
      break;
    case BackendCall::Kind::kAnchorScale: Put<double>(payload, call.anchor_scale); break;
  }
  RRR_CHECK(payload.size() < (1ull << 32)) << "back-end journal record too large";
  std::string record;
  Put<uint32_t>(record, static_cast<uint32_t>(payload.size()));
  return record + payload;
}

BackendJournalWriter::BackendJournalWriter(std::string path, int64_t resume_at) : path_(std::move(path)) {
  if (resume_at < 0) {
    file_ = std::fopen(path_.c_str(), "wb");
  } else {
    file_ = std::fopen(path_.c_str(), "r+b");
    struct stat info {};
    if (file_ != nullptr &&
        (::fstat(::fileno(file_), &info) != 0 || info.st_size < resume_at ||
         ::ftruncate(::fileno(file_), static_cast<off_t>(resume_at)) != 0 || std::fseek(file_, 0, SEEK_END) != 0)) {
      std::fclose(file_);
      throw InputError(path_, "size", "shorter than the resume state records", std::to_string(resume_at) + " bytes");
    }
  }
  if (file_ == nullptr) throw InputError(path_, "", std::string("cannot open: ") + std::strerror(errno));
}

BackendJournalWriter::~BackendJournalWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void BackendJournalWriter::Append(const BackendCall& call) {
  const std::string record = EncodeBackendCall(call);
  if (std::fwrite(record.data(), 1, record.size(), file_) != record.size()) {
    throw InputError(path_, "", std::string("write failed: ") + std::strerror(errno));
  }
}

int64_t BackendJournalWriter::Flush() {
  if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) {
    throw InputError(path_, "", std::string("write failed: ") + std::strerror(errno));
  }
  return static_cast<int64_t>(std::ftell(file_));
}

std::vector<BackendCall> ParseBackendJournal(const std::string& data, const std::string& source) {
  std::vector<BackendCall> calls;
  size_t at = 0;
  while (at < data.size()) {
    const int64_t record = static_cast<int64_t>(calls.size());
    Cursor head(data, at, data.size(), source, record);
    const uint32_t length = head.Get<uint32_t>("the record length");
    if (length > data.size() - at - 4) head.Fail("record length " + std::to_string(length) + " runs past the end");
    Cursor c(data, at + 4, at + 4 + length, source, record);
    BackendCall call;
    const uint8_t kind = c.Get<uint8_t>("the record kind");
    if (kind < 1 || kind > 4) c.Fail("unknown record kind " + std::to_string(kind));
    constexpr uint8_t kLegacyFuseBridgeReplay = 3;  // the same record as kCompleteReset
    call.kind =
        kind == kLegacyFuseBridgeReplay ? BackendCall::Kind::kCompleteReset : static_cast<BackendCall::Kind>(kind);
    if (call.kind == BackendCall::Kind::kPushFrame) {
      call.frame = c.Get<int64_t>("the frame id");
      const uint64_t tokens = c.Count("the token", 8);
      call.token.resize(tokens);
      for (double& v : call.token) {
        v = c.Get<double>("the token");
        if (!std::isfinite(v)) c.Fail("a token value that is not finite");
      }
      const uint64_t edges = c.Count("the edges", kEdgeBytes);
      for (uint64_t k = 0; k < edges; ++k) call.edges.push_back(c.Edge());
    } else if (call.kind == BackendCall::Kind::kAnchorScale) {
      call.anchor_scale = c.Get<double>("the anchor scale");
      if (!std::isfinite(call.anchor_scale) || !(call.anchor_scale > 0.0))
        c.Fail("an anchor scale that is not a positive number");
    } else {
      const uint64_t edges = c.Count("the bridge edges", kEdgeBytes + 8);
      for (uint64_t k = 0; k < edges; ++k) {
        BridgeEdge b;
        b.target = c.Get<int64_t>("a bridge edge");
        b.edge = c.Edge();
        call.bridge_edges.push_back(b);
      }
      const uint8_t has_scale = c.Get<uint8_t>("the depth scale flag");
      const double scale = c.Get<double>("the depth scale");
      if (has_scale > 1) c.Fail("depth scale flag " + std::to_string(has_scale));
      if (has_scale == 1) {
        if (!std::isfinite(scale) || !(scale > 0.0)) c.Fail("a depth scale that is not a positive number");
        call.depth_scale = scale;
      }
    }
    if (!c.done()) c.Fail("trailing bytes in the record");
    calls.push_back(std::move(call));
    at += 4 + static_cast<size_t>(length);
  }
  return calls;
}

std::vector<BackendCall> ReadBackendJournal(const std::string& path, int64_t bytes) {
  std::string data = ReadFileToString(path);
  if (bytes < 0 || static_cast<int64_t>(data.size()) < bytes) {
    throw InputError(path, "size", std::to_string(data.size()) + " bytes",
                     "at least the " + std::to_string(bytes) + " bytes the resume state records");
  }
  data.resize(static_cast<size_t>(bytes));
  return ParseBackendJournal(data, path);
}

void ReplayBackendCalls(StreamBackend& backend, const std::vector<BackendCall>& calls, const std::string& source) {
  bool reset_pending = false;
  for (size_t k = 0; k < calls.size(); ++k) {
    const BackendCall& call = calls[k];
    if (call.kind == BackendCall::Kind::kPushFrame) {
      if (reset_pending) {
        throw InputError(source, "call " + std::to_string(k), "pushes a frame before the reset's bridge replay",
                         "a journal rrr wrote");
      }
      reset_pending = backend.PushFrame(call.frame, call.token, call.edges).reset != ResetReason::kNone;
      continue;
    }
    if (call.kind == BackendCall::Kind::kAnchorScale) {
      backend.AnchorScale(call.anchor_scale);
      continue;
    }
    if (!reset_pending) {
      throw InputError(source, "call " + std::to_string(k), "replays a bridge without a reset", "a journal rrr wrote");
    }
    backend.CompleteReset(call.bridge_edges, call.depth_scale);
    reset_pending = false;
  }
  if (reset_pending) throw InputError(source, "end", "between a reset and its bridge replay", "a journal rrr wrote");
}

}  // namespace rrr
