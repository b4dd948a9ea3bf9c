// SHA-256 against the FIPS 180-2 test vectors and against the system's sha256sum.
#include "vibiso/files/checksum.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using vibiso::testing::ScratchDir;

// FIPS 180-2 appendix B vectors (also what `printf abc | sha256sum` prints).
constexpr const char* kAbc = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
constexpr const char* kEmpty = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
constexpr const char* kTwoBlock =
    "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1";
constexpr const char* kMillionA =
    "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The digest coreutils computes for `path` (an implementation independent of ours).
std::string SystemSha256(const std::string& path) {
  const std::string cmd = "sha256sum '" + path + "'";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return "";
  char buf[65] = {0};
  const size_t got = std::fread(buf, 1, 64, p);
  pclose(p);
  return std::string(buf, got);
}

TEST(Sha256Bytes, MatchesFipsVectorForAbc) { EXPECT_EQ(Sha256Bytes("abc"), kAbc); }

TEST(Sha256Bytes, MatchesFipsVectorForEmptyInput) { EXPECT_EQ(Sha256Bytes(""), kEmpty); }

TEST(Sha256Bytes, MatchesFipsVectorForTwoBlockMessage) {
  EXPECT_EQ(Sha256Bytes("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"), kTwoBlock);
}

TEST(Sha256File, MatchesFipsVectorForAbcFile) {
  ScratchDir dir;
  WriteBytes(dir.File("abc"), "abc");
  EXPECT_EQ(Sha256File(dir.File("abc")), kAbc);
}

TEST(Sha256File, MatchesFipsMillionAVectorAcrossReadBlocks) {
  ScratchDir dir;
  WriteBytes(dir.File("a"), std::string(1000000, 'a'));
  EXPECT_EQ(Sha256File(dir.File("a")), kMillionA);
}

TEST(Sha256File, EqualsSha256sumForMultiMegabyteBinaryFile) {
  ScratchDir dir;
  // 2.5 MiB of every byte value: longer than the 1 MiB read block, ends mid-block.
  std::string bytes(5 << 19, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 2654435761u) >> 13);
  const std::string path = dir.File("data with space.bin");
  WriteBytes(path, bytes);
  const std::string want = SystemSha256(path);
  ASSERT_EQ(want.size(), 64u) << "sha256sum not available";
  EXPECT_EQ(Sha256File(path), want);
  EXPECT_EQ(Sha256Bytes(bytes), want);
}

TEST(Sha256File, DigestIsLowercaseHex) {
  const std::string d = Sha256Bytes("vibiso");
  ASSERT_EQ(d.size(), 64u);
  EXPECT_EQ(d.find_first_not_of("0123456789abcdef"), std::string::npos);
}

TEST(Sha256File, MissingFileIsAnInputErrorNamingThePath) {
  ScratchDir dir;
  const std::string path = dir.File("missing.csv");
  try {
    Sha256File(path);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace vibiso
