// Runs the libFuzzer target briefly (about 10 s) on the seed corpus and fails on any crash or sanitizer
// report. Skipped (reported as such) when the target could not be built (no clang++ / libFuzzer runtime).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#ifndef AMIGOBOT_FUZZER_BINARY
#define AMIGOBOT_FUZZER_BINARY ""
#endif

TEST(FuzzPacketParser, RunsTenSecondsWithoutFindingACrash)
{
  const std::string fuzzer = AMIGOBOT_FUZZER_BINARY;
  if (fuzzer.empty() || ::access(fuzzer.c_str(), X_OK) != 0)
  {
    GTEST_SKIP() << "fuzz_packet_parser not built (needs clang++ and libclang-rt-14-dev)";
  }
  char work_dir[] = "/tmp/amigobot_fuzz_XXXXXX";
  ASSERT_NE(nullptr, ::mkdtemp(work_dir));
  const std::string log = std::string(work_dir) + "/fuzz.log";
  // New inputs go to the first (scratch) corpus; the seeds are only read. Crash files land in work_dir.
  const std::string command =
      "cd " + std::string(work_dir) + " && mkdir -p corpus && " + fuzzer +
      " -max_total_time=10 -max_len=1024 -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 corpus " +
      AMIGOBOT_FUZZ_CORPUS_DIR + " > " + log + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  const std::string output = text.str();
  // Print libFuzzer's final statistics (executions, rate) for the record.
  const size_t stats = output.find("stat::number_of_executed_units");
  if (stats != std::string::npos)
  {
    std::printf("%s\n", output.substr(stats, 400).c_str());
  }
  ASSERT_TRUE(WIFEXITED(status)) << output.substr(output.size() > 4000 ? output.size() - 4000 : 0);
  EXPECT_EQ(0, WEXITSTATUS(status)) << output.substr(output.size() > 4000 ? output.size() - 4000 : 0);
  EXPECT_NE(std::string::npos, output.find("Done")) << "libFuzzer did not finish its run";
  std::system(("rm -rf " + std::string(work_dir)).c_str());
}
