// rrr/io/npz: NumPy .npz archives (a zip of .npy members), through libzip.
//
// camera/NNNNNN.npz files (`pose`, `intrinsics`) are the per-frame camera layout of CUT3R
// and the official R^3 demo. numpy.savez writes stored (uncompressed) members and
// numpy.savez_compressed deflated ones; both are read here, and both can be written.
#pragma once

#include <map>
#include <string>

#include "rrr/io/npy.h"

namespace rrr {

// All arrays of an archive, keyed by member name without ".npy". A member that is not a
// valid .npy file, a duplicate key or a corrupt zip is an InputError naming the file.
std::map<std::string, NpyArray> ReadNpz(const std::string& path);
// The same from the bytes of an archive; `source` names it in errors.
std::map<std::string, NpyArray> ParseNpz(const std::string& bytes, const std::string& source);

// Writes an archive with one "<key>.npy" member per array, stored or deflated; atomic.
void WriteNpz(const std::string& path, const std::map<std::string, NpyArray>& arrays, bool compressed = false);

}  // namespace rrr
