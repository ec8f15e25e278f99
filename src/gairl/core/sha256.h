// SHA-256 (FIPS 180-4) of bytes and of files, as lowercase hex: the digests that shipped policy
// and dataset folders record for their files, checked when the files are loaded.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace gairl {

// Incremental hashing: update() any number of times, then hex() once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t size);
  void update(std::string_view s) { update(s.data(), s.size()); }
  std::string hex();  // the digest, 64 lowercase hex digits; ends the hashing

 private:
  void block(const uint8_t* p);
  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buf_{};
  size_t used_ = 0;      // bytes in buf_
  uint64_t length_ = 0;  // bytes hashed
};

std::string sha256_hex(std::string_view bytes);
// IoError naming the file when it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

// Checks `file` against `expected` (64 hex digits): IoError naming the file, the actual and the
// expected digest and where the latter is `recorded_in` (e.g. "DIR/policy.json") when they
// differ.
void check_sha256(const std::filesystem::path& file, const std::string& expected,
                  const std::string& recorded_in);

}  // namespace gairl
