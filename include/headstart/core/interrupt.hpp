// SIGINT / SIGTERM / SIGHUP: long commands stop at the next safe point and keep what they
// finished. A second signal is urgent: engine processes still running are killed at once
// (their last incumbent kept) and the best schedule so far is written. A third one ends the
// process outright (the default action), the way out of anything that hangs.
#pragma once

namespace headstart {

/// Installs handlers that record the signal instead of killing the process (idempotent).
void installInterruptHandlers();
/// In a forked worker: the signals only record (the parent decides when to stop hard).
void installWorkerInterruptHandlers();
/// True once SIGINT, SIGTERM or SIGHUP arrived.
bool interruptRequested();
/// True once a second signal arrived: stop without waiting for anything to end cleanly.
bool interruptUrgent();
/// The exit status of a command ended by the signal: 128 + its number (130 for SIGINT,
/// 143 for SIGTERM, 129 for SIGHUP), as shells report it; 130 when none is recorded.
int interruptExitCode();
/// Seconds an engine's process gets, after it was asked to stop for a signal, before it is
/// killed (and its last incumbent taken): a solver in its root LP or cuts looks at nothing.
inline constexpr double kInterruptGraceSeconds = 1.0;
/// For tests: pretend a signal arrived, or clear it.
void setInterruptRequested(bool value);

}  // namespace headstart
