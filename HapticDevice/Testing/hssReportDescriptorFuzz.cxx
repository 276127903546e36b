// Fuzz test of the report descriptor readers (hssHidReports.h): the hex text
// parser ParseHexBytes and the report size walker ReportSizes, on mutants of
// the HSS-FF descriptor file and of the descriptors of the emulated
// SpaceNavigator and WoodenHaptics. Oracles: accepted text has as many bytes
// as it has hexadecimal words outside comments (counted here) and reads back
// the same when printed again; accepted descriptors keep their sizes with an
// End Collection item appended and fail with a truncated item appended.
#include "hssFuzz.h"
#include "hssHidReports.h"

#include <cctype>
#include <map>

using namespace hss::haptic;

namespace
{
/// The descriptor of a umockdev file ("H: report_descriptor=HEX") as the
/// hex text ParseHexBytes reads ("05 01 09 08 ...").
std::string DescriptorOf(const std::string& umockdev)
{
  const std::string key = "report_descriptor=";
  const size_t at = umockdev.find(key);
  if (at == std::string::npos)
  {
    std::fprintf(stderr, "no report_descriptor in a umockdev file\n");
    std::exit(2);
  }
  std::string text;
  for (size_t i = at + key.size();
       i + 1 < umockdev.size() && std::isxdigit(static_cast<unsigned char>(umockdev[i])); i += 2)
    text += umockdev.substr(i, 2) + (i % 32 == 30 ? "\n" : " ");
  return text;
}

size_t Words(const std::string& text)
{
  size_t n = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
  {
    std::istringstream words(line.substr(0, line.find('#')));
    std::string w;
    while (words >> w)
      ++n;
  }
  return n;
}

bool Target(const std::string& text)
{
  std::vector<uint8_t> bytes{ 1, 2, 3 };
  std::string error;
  if (!ParseHexBytes(text, bytes, error))
  {
    if (error.empty())
      hss::fuzz::Fail("ParseHexBytes failed without an error");
    return false;
  }
  if (bytes.size() != Words(text))
    hss::fuzz::Fail("ParseHexBytes: " + std::to_string(bytes.size()) + " bytes from " +
      std::to_string(Words(text)) + " words");
  std::string printed;
  for (uint8_t b : bytes)
  {
    char w[4];
    std::snprintf(w, sizeof(w), "%02x ", b);
    printed += w;
  }
  std::vector<uint8_t> again;
  if (!ParseHexBytes(printed, again, error) || again != bytes)
    hss::fuzz::Fail("ParseHexBytes: the bytes printed again do not read back");

  std::map<std::pair<char, int>, size_t> sizes{ { { 'X', 0 }, 1 } };
  error.clear();
  if (!ReportSizes(bytes, sizes, error))
  {
    if (error.empty())
      hss::fuzz::Fail("ReportSizes failed without an error");
    return false;
  }
  for (const auto& kv : sizes)
    if (kv.first.first != 'I' && kv.first.first != 'O' && kv.first.first != 'F')
      hss::fuzz::Fail("ReportSizes: a report of kind '" + std::string(1, kv.first.first) + "'");
  std::vector<uint8_t> closed = bytes;
  closed.push_back(0xC0); // End Collection: a main item that declares no report
  std::map<std::pair<char, int>, size_t> closedSizes;
  if (!ReportSizes(closed, closedSizes, error) || closedSizes != sizes)
    hss::fuzz::Fail("ReportSizes: an End Collection item appended changed the sizes");
  std::vector<uint8_t> cut = bytes;
  cut.insert(cut.end(), { 0x27, 0xFF }); // Logical Maximum with 1 of its 4 bytes
  if (ReportSizes(cut, closedSizes, error))
    hss::fuzz::Fail("ReportSizes: a truncated item appended is accepted");
  return true;
}
} // namespace

int main(int argc, char** argv)
{
  const auto opt = hss::fuzz::ParseArgs(argc, argv);
  const std::string dir = HSS_UMOCKDEV_DIR;
  return hss::fuzz::Run("report-descriptor", opt,
    { hss::fuzz::ReadFile(HSS_FF_REPORT_DESCRIPTOR),
      DescriptorOf(hss::fuzz::ReadFile(dir + "/spacenavigator.umockdev")),
      DescriptorOf(hss::fuzz::ReadFile(dir + "/woodenhaptics.umockdev")) },
    { "FE", "fe 02", "85", "75 ", "95 ", "81 02", "91 02", "B1 02", "C0", "# c\n", "0x", "-1", "+f",
      "100", " ", "\t", "\n", "ff ff ff ff" },
    Target);
}
