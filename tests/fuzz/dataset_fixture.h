// tests/fuzz/dataset_fixture: what the dataset-reader fuzz targets (dataset_json, dataset_text)
// share. The readers' metadata parsers are reachable only through a dataset folder, so each parser
// under test gets a scratch dataset of its own, laid out once as the reader expects (image names
// to list, the other metadata files valid); each input is then written as the one metadata file
// under test, and the real reader is opened on the folder. What it returns is checked:
// - every sequence it opens holds records as docs/datasets.md promises them (CheckSequence);
// - a refusal is an rrr::InputError whose source is a file or folder of that dataset (the reader
//   names what was wrong), never another exception or an error naming no file.
// The input picks the parser by its first byte ('a' the first of the target's table, 'b' the
// second, ...; any byte picks one), the rest is the file.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "data_loaders/registry.h"
#include "data_loaders/sequence.h"
#include "rrr/core/error.h"
#include "tests/fuzz/fuzz_target.h"
#include "tests/fuzz/scratch_file.h"

namespace rrr::fuzz {

// A broken invariant is a finding: say which, then stop as a crash would.
[[noreturn]] inline void Broken(const std::string& what) {
  std::fprintf(stderr, "dataset fuzz target: %s\n", what.c_str());
  std::fflush(stderr);
  __builtin_trap();
}

// Writes `bytes` to `path`, making its folders.
inline void WriteFile(const std::string& path, const std::string& bytes) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) Broken("cannot write the scratch file " + path);
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

// The scratch dataset folder `name`, laid out by `make` the first time it is asked for.
inline std::string FixtureRoot(const std::string& name, const std::function<void(const std::string& root)>& make) {
  const std::string root = ScratchPath("datasets/" + name);
  if (!std::filesystem::is_directory(root)) {
    std::filesystem::create_directories(root);
    make(root);
  }
  return root;
}

// A registry of only the readers under test (their Register* functions), so that a fuzz build links
// just their instrumented sources.
inline rrr::DatasetRegistry RegistryOf(std::initializer_list<void (*)(rrr::DatasetRegistry&)> register_readers) {
  rrr::DatasetRegistry registry;
  for (auto register_reader : register_readers) register_reader(registry);
  return registry;
}

inline rrr::DatasetOptions Options(const std::string& name, const std::string& root, const std::string& split,
                                   std::vector<std::string> params = {}) {
  rrr::DatasetOptions o;
  o.name = name;
  o.root = root;
  o.split = split;
  o.params = std::move(params);
  return o;
}

// The one accepted failure: an InputError that names a file or folder of the dataset at `root`.
inline void CheckRefusal(const rrr::InputError& e, const std::string& root) {
  if (e.source().compare(0, root.size(), root) != 0) {
    Broken(std::string("an InputError that names no file of the dataset: ") + e.what());
  }
}

// What the readers promise of the records of a sequence they opened (data_loaders/sequence.h,
// docs/datasets.md "Representation"): a finite timestamp, a finite pose where has_pose, intrinsics
// that pass PinholeIntrinsics::Check (finite, positive focal lengths) where has_intrinsics, a
// non-negative image size. Every field is read, so over-reads show.
inline void CheckSequence(const rrr::Sequence& sequence) {
  for (const rrr::FrameRecord& r : sequence.records()) {
    if (!std::isfinite(r.timestamp)) Broken("record " + r.name + ": non-finite timestamp");
    if (r.has_pose && !r.world_from_cam.AllFinite()) Broken("record " + r.name + ": non-finite pose");
    const rrr::PinholeIntrinsics& k = r.intrinsics;
    if (r.has_intrinsics && !(std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) &&
                              std::isfinite(k.cy) && k.fx > 0.0 && k.fy > 0.0)) {
      Broken("record " + r.name + ": intrinsics that fail Check()");
    }
    if (r.width < 0 || r.height < 0) Broken("record " + r.name + ": negative image size");
    Touch(r.timestamp + r.world_from_cam.rotation().sum() + r.world_from_cam.translation().sum() + k.fx + k.fy + k.cx +
          k.cy + r.width + r.height + static_cast<double>(r.index + r.name.size() + r.files.size()));
  }
}

// Opens every sequence of an opened dataset and checks it; a refused sequence does not hide the
// others.
inline void CheckSequences(const rrr::Dataset& dataset, const std::string& root) {
  for (const std::string& name : dataset.ListSequences()) {
    try {
      CheckSequence(*dataset.OpenSequence(name));
    } catch (const rrr::InputError& e) {
      CheckRefusal(e, root);
    }
  }
}

// Opens the dataset (for parsers the reader runs when the dataset is opened: split lists, set
// lists, annotation files) and then each of its sequences.
inline void OpenAndCheck(const rrr::DatasetRegistry& registry, const rrr::DatasetOptions& options) {
  try {
    CheckSequences(*registry.Open(options), options.root);
  } catch (const rrr::InputError& e) {
    CheckRefusal(e, options.root);
  }
}

// One metadata file of the target's table: `run` writes the input as that file and opens the reader.
struct MetadataParser {
  const char* file;
  void (*run)(const std::string& bytes);
};

// The parser the input's first byte picks, run on the rest of the input.
template <std::size_t N>
void RunSelected(const MetadataParser (&parsers)[N], const uint8_t* data, size_t size) {
  if (size == 0) return;
  const std::size_t which = static_cast<unsigned char>(data[0] - 'a') % N;
  parsers[which].run(Bytes(data + 1, size - 1));
}

}  // namespace rrr::fuzz
