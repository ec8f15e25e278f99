// SHA-256 against the FIPS 180-2 test vectors (appendix B: "abc", the 448-bit two-block message,
// one million 'a'), the empty string, and files (the digest and the mismatch error).
#include "gairl/core/sha256.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gairl/core/error.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

TEST(Sha256, Fips180TestVectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1'000'000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PiecewiseUpdatesGiveTheSameDigest) {
  // Pieces that straddle the 64-byte blocks and the 56-byte padding boundary.
  const std::string text(1000, 'x');
  for (size_t cut : {size_t{1}, size_t{55}, size_t{56}, size_t{63}, size_t{64}, size_t{65}}) {
    Sha256 s;
    for (size_t i = 0; i < text.size(); i += cut) s.update(text.substr(i, cut));
    EXPECT_EQ(s.hex(), sha256_hex(text)) << cut;
  }
  for (size_t n : {size_t{55}, size_t{56}, size_t{64}})
    EXPECT_EQ(sha256_hex(std::string(n, 'a')).size(), 64u);
}

TEST(Sha256, FileDigestAndMismatchNamesFileAndBothDigests) {
  const fs::path f =
      fs::temp_directory_path() / ("gairl_sha256_test_" + std::to_string(::getpid()));
  std::ofstream(f, std::ios::binary) << "abc";
  const std::string abc = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
  EXPECT_EQ(sha256_file(f), abc);
  EXPECT_NO_THROW(check_sha256(f, abc, "x/policy.json"));
  std::ofstream(f, std::ios::binary) << "abd";
  try {
    check_sha256(f, abc, "x/policy.json");
    ADD_FAILURE() << "a changed file passed";
  } catch (const IoError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(f.string() + ": SHA-256 is " + sha256_file(f) + ", expected " + abc, 0), 0u)
        << m;
    EXPECT_NE(m.find("x/policy.json"), std::string::npos) << m;
  }
  fs::remove(f);
  EXPECT_THROW(sha256_file(f), IoError);
}

}  // namespace
}  // namespace gairl
