// The boundary between our C++ and MuJoCo's C. MuJoCo reports a fatal error by calling
// mju_user_error, which must not return; throwing from it would unwind through C frames. As in
// MuJoCo's Python bindings, CallMujoco sets a jump point before entering MuJoCo, the handler
// longjmps back to it with the message, and CallMujoco throws MujocoError from our own frame.
// Callbacks MuJoCo calls (mjcb_control, mjcb_passive) catch their own exceptions and report them
// the same way (ReportFromCallback), so no exception ever crosses a MuJoCo frame.
#ifndef FLOTILLA_MUJOCO_CALL_H_
#define FLOTILLA_MUJOCO_CALL_H_

#include <stdexcept>
#include <string>
#include <type_traits>

namespace flotilla {

// An error MuJoCo raised (mju_error), or one a callback raised while MuJoCo was running it.
class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
void CallMujocoImpl(void (*body)(void*), void* context);
}  // namespace internal

// Runs body(), which calls MuJoCo, and throws MujocoError if MuJoCo raised an error meanwhile.
// body must hold no objects with destructors: a longjmp skips them. Nests; per thread.
template <typename Body>
void CallMujoco(Body&& body) {
  using Callable = std::remove_reference_t<Body>;
  internal::CallMujocoImpl([](void* b) { (*static_cast<Callable*>(b))(); }, &body);
}

// From inside a MuJoCo callback: ends the MuJoCo call in progress, whose CallMujoco throws
// MujocoError(message). Never returns. MuJoCo's mjData is left mid-step: reset it or drop it.
[[noreturn]] void ReportFromCallback(const char* message);

// Installs the error handler above and a warning handler that logs (MuJoCo's default error
// handler waits on stdin). Every program and test calls this before touching MuJoCo.
void InstallMujocoErrorHandlers();

}  // namespace flotilla

#endif  // FLOTILLA_MUJOCO_CALL_H_
