// The JSON the hss commands print, read back with jsoncpp (the tests that
// run the commands link PkgConfig::JSONCPP).
#ifndef hssHapticTestJson_h
#define hssHapticTestJson_h

#include <json/json.h>

#include <cmath>
#include <initializer_list>
#include <memory>
#include <string>

namespace hss::haptic::test
{
/// The JSON a command printed (null when it is not JSON).
inline Json::Value ParseJson(const std::string& text)
{
  Json::CharReaderBuilder b;
  std::unique_ptr<Json::CharReader> r(b.newCharReader());
  Json::Value v;
  std::string errors;
  if (!r->parse(text.data(), text.data() + text.size(), &v, &errors))
  {
    return Json::Value();
  }
  return v;
}

/// True when a JSON array holds exactly these numbers (within tol).
inline bool JsonNumbers(const Json::Value& a, std::initializer_list<double> want, double tol = 0)
{
  if (!a.isArray() || a.size() != want.size())
  {
    return false;
  }
  Json::ArrayIndex i = 0;
  for (double w : want)
  {
    if (!a[i].isNumeric() || !(std::abs(a[i].asDouble() - w) <= tol))
    {
      return false;
    }
    ++i;
  }
  return true;
}
} // namespace hss::haptic::test

#endif
