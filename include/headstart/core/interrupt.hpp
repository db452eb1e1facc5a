// SIGINT / SIGTERM: long commands stop at the next safe point and keep what they finished.
#pragma once

namespace headstart {

/// Installs handlers that record the signal instead of killing the process (idempotent).
void installInterruptHandlers();
/// In a forked worker: the signals only record (the parent decides when to stop hard).
void installWorkerInterruptHandlers();
/// True once SIGINT or SIGTERM arrived.
bool interruptRequested();
/// For tests: pretend a signal arrived, or clear it.
void setInterruptRequested(bool value);

}  // namespace headstart
