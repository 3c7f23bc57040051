// GoogleTest main: MuJoCo's default error handler would wait on stdin, so install ours first.
#include <gtest/gtest.h>

#include "flotilla/hydrodynamics.h"

int main(int argc, char** argv) {
  flotilla::InstallMujocoErrorHandlers();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
