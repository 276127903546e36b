// hss: the HSS command-line tool.
#include "hssCommands.h"

#include <cstdio>
#include <cstring>
#include <string>

// Weak defaults let the tool link while a subcommand's file is not built.
#define HSS_WEAK __attribute__((weak))
HSS_WEAK int hssCmdData(int, char**);
HSS_WEAK int hssCmdCollide(int, char**);
HSS_WEAK int hssCmdBenchCollision(int, char**);
HSS_WEAK int hssCmdSimulate(int, char**);
HSS_WEAK int hssCmdBenchResponse(int, char**);
HSS_WEAK int hssCmdDevices(int, char**);
HSS_WEAK int hssCmdDeviceMonitor(int, char**);
HSS_WEAK int hssCmdBenchHaptic(int, char**);
HSS_WEAK int hssCmdHapticServer(int, char**);
HSS_WEAK int hssCmdBenchRealtime(int, char**);
HSS_WEAK int hssCmdCut(int, char**);
HSS_WEAK int hssCmdBenchCutting(int, char**);
HSS_WEAK int hssCmdValidate(int, char**);

namespace
{
struct Command
{
  const char* Name;
  const char* Help;
  int (*Run)(int, char**);
  /// The command prints its own, longer usage for --help.
  bool OwnHelp = false;
};

const Command Commands[] = {
  { "data", "data --out DIR: generate every mesh and scene, write DIR/manifest.json", hssCmdData,
    true },
  { "collide", "collide [--method M] [--cell-size H] [--self] [--repeat N] [--csv F] OBJ.vtu...",
    hssCmdCollide, true },
  { "simulate",
    "simulate [SCENE.json] --steps N [--dt S] [--set K=V]... [--data DIR] [--out DIR] [--json]\n"
    "      [--script TRAJ.csv]: the tool follows the offsets from its start",
    hssCmdSimulate },
  { "cut",
    "cut MESH.vtu --blade BLADE.csv [--mode split|remove] [--out OUT.vtu] [--json]:\n"
    "      cut a tet mesh along the blade's path",
    hssCmdCut, true },
  { "validate",
    "validate [--case compression|cantilever|hertz|all] [--model M] [--json OUT] [--png DIR]\n"
    "      [--quick]: the FEM laws against analytic solutions (refinement studies)",
    hssCmdValidate, true },
  { "devices", "devices [--json]: list supported HID devices", hssCmdDevices },
  { "device-monitor",
    "device-monitor [--path HIDPATH | --virtual TRAJ.csv] --seconds S [--rate HZ] [--json]",
    hssCmdDeviceMonitor },
  { "haptic-server",
    "haptic-server [--name SHM] [--virtual TRAJ.csv | --path HIDPATH] [--rate HZ] [--seconds S]\n"
    "      [--mode local|interpolate] [--max-force N] [--watchdog-timeout S]\n"
    "      [--watchdog-ramp S] [--no-realtime] [--json]:\n"
    "      run the device and the haptic loop in their own process",
    hssCmdHapticServer },
};

const Command Benches[] = {
  { "collision",
    "bench collision [--data DIR] [--json OUT] [--quick] [--scenes A,B,C,D,mixed|dense]\n"
    "      the paper's scenes A-D and 'mixed' (very different tet sizes), every method,\n"
    "      error against time, and the speed targets met or missed; 'dense': the two rotated\n"
    "      cubes (16 and 24 cells a side), a pile of organs and the liver's self-collision",
    hssCmdBenchCollision },
  { "response",
    "bench response [--data DIR] [--json OUT] [--png DIR] [--quick] [--only SECTION]\n"
    "      error against run time of the response options; 'scaling': step cost against\n"
    "      mesh size on one and two threads",
    hssCmdBenchResponse },
  { "haptic", "bench haptic [--seconds S] [--rate HZ] [--json] [--out F]", hssCmdBenchHaptic },
  { "cutting",
    "bench cutting [--data DIR] [--json OUT] [--quick]: cut length against cost, split and\n"
    "      remove, on the training kidney, kidney_fine and a fine block",
    hssCmdBenchCutting },
  { "realtime",
    "bench realtime [--data DIR] [--seconds S] [--json OUT] [--quick] [--size WxH]\n"
    "      [--scene SCENE.json [--script SESSION.csv]]\n"
    "      the app's threads on the training scene in contact (or SCENE, e.g. the excision\n"
    "      scene cutting along its script): physics, render (against the same window with\n"
    "      the physics paused) and haptic rates (against a bare 1 kHz loop)",
    hssCmdBenchRealtime },
};

bool AsksHelp(int argc, char** argv)
{
  for (int i = 0; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h"))
    {
      return true;
    }
  }
  return false;
}

int Usage(FILE* out)
{
  std::fprintf(out, "usage: hss COMMAND [ARGS]\n\ncommands:\n");
  for (const auto& c : Commands)
  {
    if (c.Run)
    {
      std::fprintf(out, "  %s\n", c.Help);
    }
  }
  for (const auto& c : Benches)
  {
    if (c.Run)
    {
      std::fprintf(out, "  %s\n", c.Help);
    }
  }
  return out == stderr ? 2 : 0;
}

template<size_t N>
int Dispatch(const Command (&table)[N], const char* name, int argc, char** argv)
{
  for (const auto& c : table)
  {
    if (std::strcmp(c.Name, name) == 0 && c.Run)
    {
      if (!c.OwnHelp && AsksHelp(argc, argv))
      {
        std::printf("usage: hss %s\n", c.Help);
        return 0;
      }
      return c.Run(argc, argv);
    }
  }
  std::fprintf(stderr, "hss: unknown command '%s'\n", name);
  return Usage(stderr);
}
} // namespace

int main(int argc, char** argv)
{
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))
  {
    return Usage(argc < 2 ? stderr : stdout);
  }
  if (!std::strcmp(argv[1], "bench"))
  {
    if (argc < 3)
    {
      return Usage(stderr);
    }
    return Dispatch(Benches, argv[2], argc - 3, argv + 3);
  }
  return Dispatch(Commands, argv[1], argc - 2, argv + 2);
}
