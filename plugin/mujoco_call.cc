#include "flotilla/mujoco_call.h"

#include <mujoco/mujoco.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

namespace flotilla {
namespace {

// the innermost CallMujoco on this thread
struct JumpPoint {
  std::jmp_buf buffer;
  char message[1024];
  volatile bool from_callback;  // the message is ours, not MuJoCo's
  JumpPoint* outer;
};
thread_local JumpPoint* t_jump = nullptr;

void ErrorHandler(const char* message) {
  if (JumpPoint* jump = t_jump) {
    std::snprintf(jump->message, sizeof(jump->message), "%s", message);
    std::longjmp(jump->buffer, 1);
  }
  // MuJoCo called outside CallMujoco (a test stepping a model by hand, the compiler): nothing to
  // jump to, and returning would let MuJoCo go on with a broken state
  throw MujocoError(std::string("MuJoCo error: ") + message);
}

// divergence warnings name internal indices; the simulations report them with the vessel's name
void WarningHandler(const char* message) {
  if (std::strncmp(message, "Nan, Inf or huge value", 22) == 0) return;
  std::fprintf(stderr, "MuJoCo warning: %s\n", message);
}

}  // namespace

namespace internal {

void CallMujocoImpl(void (*body)(void*), void* context) {
  JumpPoint jump;
  jump.message[0] = '\0';
  jump.from_callback = false;
  jump.outer = t_jump;
  if (setjmp(jump.buffer) == 0) {
    t_jump = &jump;
    try {
      body(context);
    } catch (...) {
      t_jump = jump.outer;  // never leave a jump point into a frame that is gone
      throw;
    }
    t_jump = jump.outer;
    return;
  }
  t_jump = jump.outer;
  throw MujocoError(jump.from_callback ? std::string(jump.message) : std::string("MuJoCo error: ") + jump.message);
}

}  // namespace internal

void ReportFromCallback(const char* message) {
  if (JumpPoint* jump = t_jump) {
    std::snprintf(jump->message, sizeof(jump->message), "%s", message);
    jump->from_callback = true;
    std::longjmp(jump->buffer, 1);
  }
  throw MujocoError(message);  // MuJoCo run by hand, outside CallMujoco (tests)
}

void InstallMujocoErrorHandlers() {
  mju_user_error = ErrorHandler;
  mju_user_warning = WarningHandler;
}

}  // namespace flotilla
