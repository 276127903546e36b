// The hss subcommands. Each is `int hssCmdX(int argc, char** argv)` where
// argv[0] is the first argument after the subcommand's name; it returns the
// process exit code. Add a line here and one in hss.cxx's table per command.
#ifndef hssCommands_h
#define hssCommands_h

int hssCmdData(int argc, char** argv);
int hssCmdCollide(int argc, char** argv);
int hssCmdBenchCollision(int argc, char** argv);
int hssCmdSimulate(int argc, char** argv);
int hssCmdBenchResponse(int argc, char** argv);
int hssCmdDevices(int argc, char** argv);
int hssCmdDeviceMonitor(int argc, char** argv);
int hssCmdBenchHaptic(int argc, char** argv);
int hssCmdHapticServer(int argc, char** argv);
int hssCmdBenchRealtime(int argc, char** argv);
int hssCmdCut(int argc, char** argv);
int hssCmdBenchCutting(int argc, char** argv);
int hssCmdValidate(int argc, char** argv);

#endif
