#include "hssParse.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hss
{
bool ParseFiniteNumber(const char* begin, const char* end, double& v)
{
  if (!begin || end <= begin || std::isspace(static_cast<unsigned char>(*begin)))
  {
    return false;
  }
  // strtod needs a terminated string: a copy (numbers are short; a long
  // run of digits is copied once and still parsed exactly).
  const std::string text(begin, end);
  char* stop = nullptr;
  v = std::strtod(text.c_str(), &stop); // ERANGE on underflow is fine: see the header
  return stop == text.c_str() + text.size() && std::isfinite(v);
}

bool ParseInteger(const std::string& text, long long& v)
{
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0])))
  {
    return false;
  }
  char* stop = nullptr;
  errno = 0;
  v = std::strtoll(text.c_str(), &stop, 10);
  return errno == 0 && stop == text.c_str() + text.size(); // a NUL inside is not the end
}

std::string TrimBlanks(const std::string& s)
{
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  size_t b = 0, e = s.size();
  while (b < e && blank(s[b]))
  {
    ++b;
  }
  while (e > b && blank(s[e - 1]))
  {
    --e;
  }
  return s.substr(b, e - b);
}

std::vector<std::string> SplitCsvLine(const std::string& line)
{
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ','))
  {
    out.push_back(TrimBlanks(cell));
  }
  if (!line.empty() && line.back() == ',')
  {
    out.emplace_back();
  }
  return out;
}

bool ReadTextFile(const std::string& path, std::string& text, std::string& error)
{
  std::ifstream f(path, std::ios::binary);
  if (!f)
  {
    error = "cannot open '" + path + "'";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  text = ss.str();
  return true;
}
} // namespace hss
