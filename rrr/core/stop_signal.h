// rrr/core/stop_signal: SIGINT / SIGTERM as a request to stop at the next safe point.
//
// A long job (a reconstruction, a training run) stopped by Ctrl-C or by a scheduler's SIGTERM
// should not lose what it has done: while a StopSignals is alive, the first SIGINT or SIGTERM only
// records itself; the job polls StopRequested() between frames or steps, finishes the current one,
// writes consistent outputs (a checkpoint, the aggregate files) and exits with 128 + the signal
// (130 / 143), as a shell reports a process killed by it. A second signal of either kind takes the
// default action at once, so a job that does not reach a safe point can still be stopped.
#pragma once

namespace rrr {

class StopSignals {
 public:
  StopSignals();   // installs the handlers (and clears an earlier request)
  ~StopSignals();  // restores the previous handlers
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};

// Whether a SIGINT / SIGTERM arrived under a StopSignals, and which (0: none).
bool StopRequested();
int StopSignal();
// The exit status for a job stopped by `signal` (128 + signal).
int ExitStatusForSignal(int signal);
// "SIGINT", "SIGTERM", else "a signal".
const char* StopSignalName(int signal);

}  // namespace rrr
