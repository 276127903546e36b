// Private to Filters/Response (not installed): the setting keys that
// hssSimulationOptions.cxx (the key table), hssSimulationScene.cxx (scene
// files) and hssSimulationInstrument.cxx (ports.*, instrument.*, task.*,
// scope.*) share. Keys are matched in lower case.
#ifndef hssSimulationKeys_h
#define hssSimulationKeys_h

#include "hssSimulation.h"

#include <string>

namespace hss::response
{
std::string Lower(std::string s);
/// "a,b,c,..." (spaces allowed) as exactly n finite numbers into out.
bool NumberList(const std::string& value, int n, double* out);
/// Whether `key` is a setting; if it is, what its value must be in `expected`.
bool IsSetting(const std::string& key, std::string& expected);
/// Keys that set several others: applied before every other key of a scene
/// file, so that the explicit keys win whatever their order in the file.
bool IsShorthand(const std::string& key);
/// Keys whose value is a list: a JSON array of scalars is a comma list.
bool IsList(const std::string& key);
/// A mesh name that contains '/' or ends in ".vtu" is a file path (in a
/// scene file: absolute, or relative to the file); any other name is
/// data.dir/NAME.vtu.
bool IsMeshPath(const std::string& name);
/// The organ's name for a mesh name: a path's file name without ".vtu".
std::string MeshName(const std::string& name);

// The instrument's keys (hssSimulationInstrument.cxx); `key` in lower case.
bool IsInstrumentKey(const std::string& key);
bool IsInstrumentList(const std::string& key);
bool SetInstrumentKey(
  SimulationSettings& s, const std::string& key, const std::string& value, std::string& why);
} // namespace hss::response

#endif
