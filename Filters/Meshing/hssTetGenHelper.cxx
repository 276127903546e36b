// hss-tetgen: the child process of RunTetGenInChild (hssTetGenProcess.h).
// Reads one TetGen request on standard input, runs TetGen, writes the result
// on file descriptor 3; TetGen's console output goes to standard output.
// Not meant to be run by hand.
#include "hssTetGenProcess.h"

int main()
{
  return hss::meshing::detail::RunTetGenHelper(0, 3);
}
