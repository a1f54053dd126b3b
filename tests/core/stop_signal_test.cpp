// tests/core/stop_signal_test: under StopSignals a SIGINT / SIGTERM is recorded, not fatal; the
// previous handlers come back afterwards; a second signal takes the default action (in a child).
#include "rrr/core/stop_signal.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

namespace rrr {
namespace {

int g_seen = 0;
extern "C" void CountSignal(int) { ++g_seen; }

TEST(StopSignals, FirstSignalIsRecordedAndPreviousHandlersComeBack) {
  std::signal(SIGTERM, CountSignal);
  {
    const StopSignals stop;
    EXPECT_FALSE(StopRequested());
    std::raise(SIGTERM);
    EXPECT_TRUE(StopRequested());
    EXPECT_EQ(StopSignal(), SIGTERM);
    EXPECT_EQ(ExitStatusForSignal(StopSignal()), 143);
    EXPECT_STREQ(StopSignalName(StopSignal()), "SIGTERM");
  }
  EXPECT_EQ(g_seen, 0);
  std::raise(SIGTERM);  // the test's own handler again
  EXPECT_EQ(g_seen, 1);
  std::signal(SIGTERM, SIG_DFL);
  {
    const StopSignals stop;  // a new scope starts without a request
    EXPECT_FALSE(StopRequested());
    std::raise(SIGINT);
    EXPECT_EQ(StopSignal(), SIGINT);
    EXPECT_EQ(ExitStatusForSignal(SIGINT), 130);
  }
}

TEST(StopSignals, SecondSignalTerminates) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const StopSignals stop;
    std::raise(SIGINT);
    std::raise(SIGINT);  // default action: the child dies of SIGINT here
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGINT);
}

}  // namespace
}  // namespace rrr
