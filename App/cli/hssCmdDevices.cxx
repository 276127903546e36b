// hss devices [--json]: the supported HID devices on this system.
#include "hssCliUtil.h"
#include "hssCommands.h"

#include "hssHapticCli.h"
#ifdef HSS_HAVE_HIDAPI
#include "hssHidDevice.h"
#endif

#include <cstdio>

int hssCmdDevices(int argc, char** argv)
{
  hss::cli::Args args(argc, argv);
  const bool asJson = args.Flag("json");
  if (!args.UnknownOption().empty() || !args.Rest().empty())
  {
    return hss::haptic::cli::UsageError("devices", args.UnknownOption(), "hss devices [--json]");
  }
  std::vector<hss::haptic::DeviceInfo> list;
#ifdef HSS_HAVE_HIDAPI
  std::string error;
  list = hss::haptic::EnumerateHidDevices(&error);
  if (!error.empty())
  {
    return hss::haptic::cli::Fail("devices", error);
  }
#endif
  if (asJson)
  {
    Json::Value devices(Json::arrayValue);
    for (const auto& d : list)
    {
      devices.append(hss::cli::JsonObject(
        { { "driver", Json::Value(d.Driver) }, { "vendor_id", hss::cli::JsonNumber(d.VendorId) },
          { "product_id", hss::cli::JsonNumber(d.ProductId) }, { "path", Json::Value(d.Path) },
          { "name", Json::Value(d.Name) }, { "force_output", Json::Value(d.ForceOutput) } }));
    }
    const std::string out = hss::cli::JsonText(hss::cli::JsonObject({ { "devices", devices } }));
    std::printf("%s\n", out.c_str());
    return 0;
  }
  if (list.empty())
  {
    std::printf("no supported HID devices found\n");
  }
  for (const auto& d : list)
  {
    std::printf("%-10s %04x:%04x %-16s %s%s\n", d.Driver.c_str(), d.VendorId, d.ProductId,
      d.Path.c_str(), d.Name.c_str(), d.ForceOutput ? " (force output)" : "");
  }
  return 0;
}
