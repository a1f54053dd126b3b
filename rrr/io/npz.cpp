// rrr/io/npz: see npz.h. Archives are read and built through libzip; nothing here parses
// or writes zip structures by hand.
#include "rrr/io/npz.h"

#include <zip.h>

#include <memory>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

constexpr char kNpySuffix[] = ".npy";
constexpr size_t kNpySuffixSize = 4;

std::string ZipErrorText(zip_error_t* error) { return zip_error_strerror(error); }

struct ZipCloser {
  void operator()(zip_t* archive) const { zip_discard(archive); }
};
struct ZipFileCloser {
  void operator()(zip_file_t* file) const { zip_fclose(file); }
};

// Reads one member completely; its size must match the central directory.
std::string ReadMember(zip_t* archive, zip_uint64_t index, const std::string& path, const std::string& name) {
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_stat_index(archive, index, 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE)) {
    throw InputError(path, "member '" + name + "'", "cannot stat zip member: " + std::string(zip_strerror(archive)),
                     "a readable zip member");
  }
  std::unique_ptr<zip_file_t, ZipFileCloser> file(zip_fopen_index(archive, index, 0));
  if (!file) {
    throw InputError(path, "member '" + name + "'", "cannot open zip member: " + std::string(zip_strerror(archive)),
                     "a stored or deflated member");
  }
  // Read in chunks so a member that lies about its size cannot make us allocate it up front.
  std::string contents;
  char buffer[1 << 16];
  while (true) {
    const zip_int64_t n = zip_fread(file.get(), buffer, sizeof(buffer));
    if (n < 0) {
      throw InputError(path, "member '" + name + "'",
                       "corrupt zip member: " + std::string(zip_file_strerror(file.get())), "an intact archive");
    }
    if (n == 0) break;
    contents.append(buffer, static_cast<size_t>(n));
    if (contents.size() > stat.size) break;
  }
  if (contents.size() != stat.size) {
    throw InputError(
        path, "member '" + name + "'",
        "member holds " + std::to_string(contents.size()) + " bytes, directory says " + std::to_string(stat.size),
        "an intact archive");
  }
  return contents;
}

// Every "<key>.npy" member of an open archive, parsed.
std::map<std::string, NpyArray> ReadArrays(zip_t* archive, const std::string& path) {
  const zip_int64_t count = zip_get_num_entries(archive, 0);
  if (count < 0) throw InputError(path, "", "cannot list zip members", "a .npz (zip) file");
  std::map<std::string, NpyArray> arrays;
  for (zip_int64_t i = 0; i < count; ++i) {
    const char* raw_name = zip_get_name(archive, static_cast<zip_uint64_t>(i), ZIP_FL_ENC_GUESS);
    if (raw_name == nullptr) throw InputError(path, "member " + std::to_string(i), "unnamed zip member", "a name");
    const std::string name = raw_name;
    if (name.size() <= kNpySuffixSize || name.compare(name.size() - kNpySuffixSize, kNpySuffixSize, kNpySuffix) != 0) {
      throw InputError(path, "member '" + name + "'", "archive member is not a .npy file", "members named <key>.npy");
    }
    const std::string key = name.substr(0, name.size() - kNpySuffixSize);
    const std::string bytes = ReadMember(archive, static_cast<zip_uint64_t>(i), path, name);
    if (arrays.count(key) != 0) throw InputError(path, "member '" + name + "'", "duplicate key", "unique member names");
    arrays.emplace(key, ParseNpy(bytes, path + ":" + name));
  }
  return arrays;
}

}  // namespace

std::map<std::string, NpyArray> ReadNpz(const std::string& path) {
  int error_code = 0;
  std::unique_ptr<zip_t, ZipCloser> archive(zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &error_code));
  if (!archive) {
    zip_error_t error;
    zip_error_init_with_code(&error, error_code);
    const std::string text = ZipErrorText(&error);
    zip_error_fini(&error);
    throw InputError(path, "", "cannot open as a zip archive: " + text, "a .npz (zip) file");
  }
  return ReadArrays(archive.get(), path);
}

std::map<std::string, NpyArray> ParseNpz(const std::string& bytes, const std::string& source) {
  zip_error_t error;
  zip_error_init(&error);
  // A buffer source over `bytes` (not copied, not freed by libzip: freep = 0).
  zip_source_t* buffer = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  if (buffer == nullptr) {
    const std::string text = ZipErrorText(&error);
    zip_error_fini(&error);
    throw InputError(source, "", "cannot read as a zip archive: " + text, "a .npz (zip) file");
  }
  std::unique_ptr<zip_t, ZipCloser> archive(zip_open_from_source(buffer, ZIP_RDONLY | ZIP_CHECKCONS, &error));
  if (!archive) {
    zip_source_free(buffer);
    const std::string text = ZipErrorText(&error);
    zip_error_fini(&error);
    throw InputError(source, "", "cannot open as a zip archive: " + text, "a .npz (zip) file");
  }
  zip_error_fini(&error);
  return ReadArrays(archive.get(), source);
}

void WriteNpz(const std::string& path, const std::map<std::string, NpyArray>& arrays, bool compressed) {
  // numpy writes an empty zip for no arrays; libzip writes no file at all, so require one.
  RRR_CHECK(!arrays.empty()) << "WriteNpz(" << path << ") with no arrays";
  // Build the archive in memory (a libzip buffer source), then write it atomically.
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &error);
  RRR_CHECK(buffer != nullptr) << "zip_source_buffer_create: " << ZipErrorText(&error);
  zip_t* archive = zip_open_from_source(buffer, ZIP_TRUNCATE, &error);
  if (archive == nullptr) {
    zip_source_free(buffer);
    RRR_CHECK(false) << "zip_open_from_source: " << ZipErrorText(&error);
  }
  zip_source_keep(buffer);           // keep the buffer alive after zip_close so we can read it back
  std::vector<std::string> members;  // must outlive zip_close, which reads them
  members.reserve(arrays.size());
  auto fail = [&](const std::string& what) {
    const std::string text = zip_strerror(archive);
    zip_discard(archive);
    zip_source_free(buffer);
    RRR_CHECK(false) << what << " for " << path << ": " << text;
  };
  for (const auto& [key, array] : arrays) {
    RRR_CHECK(!key.empty()) << "empty npz key for " << path;
    members.push_back(SerializeNpy(array));
    zip_source_t* member = zip_source_buffer(archive, members.back().data(), members.back().size(), 0);
    if (member == nullptr) fail("zip_source_buffer");
    const zip_int64_t index = zip_file_add(archive, (key + kNpySuffix).c_str(), member, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      zip_source_free(member);
      fail("zip_file_add");
    }
    if (zip_set_file_compression(archive, static_cast<zip_uint64_t>(index), compressed ? ZIP_CM_DEFLATE : ZIP_CM_STORE,
                                 0) != 0) {
      fail("zip_set_file_compression");
    }
  }
  if (zip_close(archive) != 0) fail("zip_close");
  std::string bytes;
  if (zip_source_open(buffer) != 0) {
    zip_source_free(buffer);
    RRR_CHECK(false) << "cannot reopen the zip buffer for " << path;
  }
  char chunk[1 << 16];
  zip_int64_t n;
  while ((n = zip_source_read(buffer, chunk, sizeof(chunk))) > 0) bytes.append(chunk, static_cast<size_t>(n));
  zip_source_close(buffer);
  zip_source_free(buffer);
  RRR_CHECK(n == 0) << "reading the zip buffer for " << path << " failed";
  WriteFileAtomic(path, bytes);
}

}  // namespace rrr
