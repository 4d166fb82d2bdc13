// A fuzz target's check over its committed corpus (tests/fuzz/corpus/<target>/): the inputs
// libFuzzer found interesting, the crashes it found (fixed since) and the hand-written seeds.
// Seeds named ok_* must be accepted, bad_* rejected with a clean error; every other input must
// be one or the other. Built once per target (LEGI_FUZZ_CORPUS) with that target's source.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_check.h"
#include "test_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace legi::fuzz {
namespace {

std::vector<std::string> CorpusFiles() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(
           test::Source(std::string("tests/fuzz/corpus/") + LEGI_FUZZ_CORPUS))) {
    if (e.is_regular_file()) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const uint8_t* Data(const std::string& bytes) {
  return reinterpret_cast<const uint8_t*>(bytes.data());
}

TEST(Corpus, EveryInputIsAcceptedOrRejectedCleanly) {
  std::vector<std::string> files = CorpusFiles();
  ASSERT_GE(files.size(), 10u) << "the corpus is missing";
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    std::string bytes = Bytes(f);
    EXPECT_EQ(LLVMFuzzerTestOneInput(Data(bytes), bytes.size()), 0);
  }
}

TEST(Corpus, NamedSeedsGetTheirVerdict) {
  int accepted = 0, rejected = 0;
  for (const std::string& f : CorpusFiles()) {
    std::string name = std::filesystem::path(f).filename().string();
    bool ok = name.rfind("ok_", 0) == 0, bad = name.rfind("bad_", 0) == 0;
    if (!ok && !bad) continue;
    SCOPED_TRACE(f);
    std::string bytes = Bytes(f);
    Verdict v = Check(Data(bytes), bytes.size());
    EXPECT_EQ(v, ok ? Verdict::kAccepted : Verdict::kRejected);
    (ok ? accepted : rejected) += 1;
  }
  EXPECT_GE(accepted, 2) << "seeds named ok_*";
  EXPECT_GE(rejected, 5) << "seeds named bad_*";
}

}  // namespace
}  // namespace legi::fuzz
