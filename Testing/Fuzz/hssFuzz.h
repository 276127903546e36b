// A deterministic, seeded mutation fuzzer for the parsers' fuzz tests
// (header only, no dependencies). Each fuzz test gives it valid seed inputs,
// a dictionary of tokens of the format and a target that parses one input
// and checks what it returned; Run() feeds the target mutants of the seeds:
// bit flips, byte sets, inserts and deletes, duplicated and moved ranges,
// splices of two seeds (bytes and whole lines), dictionary tokens, numbers
// replaced by boundary numbers, runs of one character (deep nesting) and
// truncation, one to eight of them stacked, sometimes on the previous mutant.
// The same seed gives the same inputs on every machine.
//
// A target returns true when the parser accepted the input, false when it
// rejected it, and calls hss::fuzz::Fail() when an outcome is wrong (the
// oracle failed). Run() fails when an oracle failed, when the target threw,
// or when fewer than `minAccepted` (or `minRejected`) of the inputs were
// accepted (rejected): a fuzzer whose mutants never reach the parser's
// success path, or never its error paths, tests nothing.
//
// Command line of every fuzz test: --iterations N (default 100000),
// --seed S (default 1), --dump K FILE (write input number K to FILE and
// stop), --replay FILE (run the target on one file). A sanitizer report or a
// crash prints the number of the input it happened on, for --dump.
#ifndef hssFuzz_h
#define hssFuzz_h

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#if defined(__SANITIZE_ADDRESS__) && __has_include(<sanitizer/common_interface_defs.h>)
#include <sanitizer/common_interface_defs.h>
#define HSS_FUZZ_DEATH_CALLBACK 1
#endif

namespace hss::fuzz
{
struct Options
{
  std::uint64_t Iterations = 100000;
  std::uint64_t Seed = 1;
  std::int64_t Dump = -1; ///< --dump K FILE
  std::string DumpFile;
  std::string Replay; ///< --replay FILE
};

/// The fuzz tests' command line (see the top of this file); exits 2 on a bad one.
inline Options ParseArgs(int argc, char** argv)
{
  Options o;
  auto number = [&](int i) -> std::uint64_t
  {
    char* end = nullptr;
    const unsigned long long v = i < argc ? std::strtoull(argv[i], &end, 10) : 0;
    if (i >= argc || !end || *end || end == argv[i])
    {
      std::fprintf(stderr, "fuzz: %s expects a non-negative integer\n", argv[i - 1]);
      std::exit(2);
    }
    return v;
  };
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--iterations")
      o.Iterations = number(++i);
    else if (a == "--seed")
      o.Seed = number(++i);
    else if (a == "--dump" && i + 2 < argc)
    {
      o.Dump = static_cast<std::int64_t>(number(++i));
      o.DumpFile = argv[++i];
    }
    else if (a == "--replay" && i + 1 < argc)
      o.Replay = argv[++i];
    else
    {
      std::fprintf(stderr,
        "fuzz: unknown argument '%s'\nusage: %s [--iterations N] [--seed S] "
        "[--dump K FILE | --replay FILE]\n",
        a.c_str(), argv[0]);
      std::exit(2);
    }
  }
  return o;
}

namespace detail
{
inline std::vector<std::string>& Failures()
{
  static std::vector<std::string> f;
  return f;
}
inline volatile std::int64_t CurrentInput = -1;

inline void SayInput()
{
  char buf[160];
  const int n = std::snprintf(buf, sizeof(buf),
    "\nfuzz: died on input %lld (reproduce: --dump %lld FILE, then --replay FILE)\n",
    static_cast<long long>(CurrentInput), static_cast<long long>(CurrentInput));
  if (n > 0 && CurrentInput >= 0)
  {
    [[maybe_unused]] const ssize_t w = ::write(2, buf, static_cast<size_t>(n));
  }
}

#ifndef HSS_FUZZ_DEATH_CALLBACK
inline void OnSignal(int sig)
{
  SayInput();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
#endif

inline void InstallDeathNote()
{
#ifdef HSS_FUZZ_DEATH_CALLBACK
  __sanitizer_set_death_callback(&SayInput);
#else
  std::signal(SIGSEGV, &OnSignal);
  std::signal(SIGABRT, &OnSignal);
  std::signal(SIGFPE, &OnSignal);
  std::signal(SIGBUS, &OnSignal);
#endif
}

/// Printable form of an input for messages (at most `max` bytes).
inline std::string Escape(const std::string& s, size_t max = 200)
{
  std::string out;
  for (size_t i = 0; i < s.size() && i < max; ++i)
  {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\')
      out += static_cast<char>(c);
    else
    {
      char b[8];
      std::snprintf(b, sizeof(b), "\\x%02x", c);
      out += b;
    }
  }
  if (s.size() > max)
    out += "...(" + std::to_string(s.size()) + " bytes)";
  return out;
}
} // namespace detail

/// Records a failed oracle for the current input; Run() fails at the end.
inline void Fail(const std::string& what)
{
  auto& f = detail::Failures();
  if (f.size() < 20)
    f.push_back("input " + std::to_string(detail::CurrentInput) + ": " + what);
  else if (f.size() == 20)
    f.push_back("(more failures not shown)");
}

/// Boundary numbers of the integer and floating-point types parsers meet.
inline const std::vector<std::string>& BoundaryNumbers()
{
  static const std::vector<std::string> n = { "0", "-0", "1", "-1", "2", "7", "8", "127", "128",
    "255", "256", "-128", "32767", "32768", "-32768", "65535", "65536", "1024", "1025", "1048576",
    "1048577", "2147483647", "2147483648", "-2147483648", "-2147483649", "4294967295", "4294967296",
    "9223372036854775807", "9223372036854775808", "-9223372036854775808", "18446744073709551615",
    "18446744073709551616", "1e308", "1.7976931348623157e308", "1e309", "-1e309", "4.9e-324",
    "2.2250738585072014e-308", "1e-400", "nan", "NaN", "-nan", "inf", "-inf", "infinity", "0x10",
    "0x7fffffff", "1.5", "-0.5", "1e", ".", "-", "+", "00", "1e+", "0.0",
    "123456789012345678901234567890" };
  return n;
}

class Mutator
{
public:
  Mutator(std::uint64_t seed, std::vector<std::string> seeds, std::vector<std::string> dictionary,
    size_t maxSize = 1 << 16)
    : Rng(seed)
    , Seeds(std::move(seeds))
    , Dictionary(std::move(dictionary))
    , MaxSize(maxSize)
  {
    if (this->Seeds.empty())
      this->Seeds.emplace_back();
    for (const std::string& s : this->Seeds)
    {
      std::istringstream in(s);
      std::string line;
      while (std::getline(in, line))
        this->Lines.push_back(line + "\n");
    }
    if (this->Lines.empty())
      this->Lines.emplace_back("\n");
    const auto& b = BoundaryNumbers();
    this->Dictionary.insert(this->Dictionary.end(), b.begin(), b.end());
  }

  /// The next input: a seed as it is now and then (one in 16), otherwise
  /// a stack of mutations of a seed or of the previous input.
  std::string Next()
  {
    if (this->Below(16) == 0 || this->Previous.empty())
      this->Previous = this->Seeds[this->Below(this->Seeds.size())];
    std::string s =
      this->Below(4) == 0 ? this->Previous : this->Seeds[this->Below(this->Seeds.size())];
    const int stack = 1 << this->Below(4); // 1, 2, 4 or 8 mutations
    for (int i = 0; i < stack; ++i)
      this->MutateOnce(s);
    if (s.size() > this->MaxSize)
      s.resize(this->MaxSize);
    this->Previous = s;
    return s;
  }

  size_t Below(size_t n) { return n ? static_cast<size_t>(this->Rng() % n) : 0; }

private:
  size_t Pos(const std::string& s) { return this->Below(s.size() + 1); }

  const std::string& OtherSeed() { return this->Seeds[this->Below(this->Seeds.size())]; }

  void MutateOnce(std::string& s)
  {
    static const char special[] = { '\0', '\n', '\r', ',', '=', ' ', '"', '{', '}', '[', ']', ':',
      '#', '.', '-', '+', 'e', '\x7f', '\x80', '\xff', '0', '9' };
    switch (this->Below(14))
    {
      case 0: // flip a bit
        if (!s.empty())
          s[this->Below(s.size())] ^= static_cast<char>(1 << this->Below(8));
        break;
      case 1: // set a byte: random or special
        if (!s.empty())
          s[this->Below(s.size())] = this->Below(2) ? static_cast<char>(this->Below(256))
                                                    : special[this->Below(sizeof(special))];
        break;
      case 2: // insert random bytes
      {
        const size_t n = 1 + this->Below(8);
        std::string b;
        for (size_t i = 0; i < n; ++i)
          b += static_cast<char>(this->Below(256));
        s.insert(this->Pos(s), b);
        break;
      }
      case 3: // delete a range
        if (!s.empty())
        {
          const size_t at = this->Below(s.size());
          s.erase(at, 1 + this->Below(this->Below(4) ? 4 : 64));
        }
        break;
      case 4: // duplicate a range elsewhere
        if (!s.empty())
        {
          const size_t at = this->Below(s.size());
          const std::string r = s.substr(at, 1 + this->Below(32));
          s.insert(this->Pos(s), r);
        }
        break;
      case 5: // splice: a prefix of this, a suffix of another seed
      {
        const std::string& o = this->OtherSeed();
        s = s.substr(0, this->Pos(s)) + o.substr(this->Below(o.size() + 1));
        break;
      }
      case 6: // a line of some seed, inserted at a line start
      {
        const std::string& line = this->Lines[this->Below(this->Lines.size())];
        size_t at = this->Pos(s);
        const size_t nl = at ? s.rfind('\n', at - 1) : std::string::npos;
        at = nl == std::string::npos ? 0 : nl + 1;
        s.insert(at, line);
        break;
      }
      case 7: // delete a whole line
      {
        if (s.empty())
          break;
        const size_t at = this->Below(s.size());
        const size_t b = at ? s.rfind('\n', at - 1) : std::string::npos;
        const size_t e = s.find('\n', at);
        const size_t from = b == std::string::npos ? 0 : b + 1;
        s.erase(from, e == std::string::npos ? std::string::npos : e + 1 - from);
        break;
      }
      case 8: // a dictionary token
        if (!this->Dictionary.empty())
          s.insert(this->Pos(s), this->Dictionary[this->Below(this->Dictionary.size())]);
        break;
      case 9: // a number (run of digits) replaced by a boundary number
      {
        const auto& b = BoundaryNumbers();
        const std::string& n = b[this->Below(b.size())];
        size_t at = this->Pos(s);
        while (at < s.size() && !(s[at] >= '0' && s[at] <= '9'))
          ++at;
        size_t e = at;
        while (e < s.size() &&
          ((s[e] >= '0' && s[e] <= '9') || s[e] == '.' || s[e] == 'e' || s[e] == '-'))
          ++e;
        if (at < s.size())
          s.replace(at, e - at, n);
        else
          s.insert(this->Pos(s), n);
        break;
      }
      case 10: // truncate
        s.resize(this->Below(s.size() + 1));
        break;
      case 11: // a run of one character: nesting, long tokens, long lines
      {
        const char c = this->Below(2) ? special[this->Below(sizeof(special))]
                                      : (s.empty() ? 'a' : s[this->Below(s.size())]);
        s.insert(this->Pos(s), std::string(1 + this->Below(this->Below(8) ? 16 : 4096), c));
        break;
      }
      case 12: // overwrite a range with bytes of another seed
      {
        const std::string& o = this->OtherSeed();
        if (s.empty() || o.empty())
          break;
        const size_t from = this->Below(o.size());
        const size_t n = std::min(o.size() - from, 1 + this->Below(16));
        const size_t at = this->Below(s.size());
        s.replace(at, std::min(n, s.size() - at), o.substr(from, n));
        break;
      }
      default: // swap two bytes
        if (s.size() > 1)
          std::swap(s[this->Below(s.size())], s[this->Below(s.size())]);
        break;
    }
  }

  std::mt19937_64 Rng;
  std::vector<std::string> Seeds, Lines, Dictionary;
  size_t MaxSize;
  std::string Previous;
};

/// Runs `target` on opt.Iterations mutants (or on the --replay file) and
/// prints a summary. Returns the process exit code: 0 when every oracle held
/// and the accepted and rejected fractions reached their minimums.
inline int Run(const char* name, const Options& opt, std::vector<std::string> seeds,
  std::vector<std::string> dictionary, const std::function<bool(const std::string&)>& target,
  double minAccepted = 0.01, double minRejected = 0.01)
{
  detail::InstallDeathNote();
  auto call = [&](const std::string& input, bool& accepted)
  {
    try
    {
      accepted = target(input);
    }
    catch (const std::exception& e)
    {
      Fail(std::string("threw ") + e.what() + " on '" + detail::Escape(input) + "'");
    }
    catch (...)
    {
      Fail("threw a non-standard exception on '" + detail::Escape(input) + "'");
    }
  };
  if (!opt.Replay.empty())
  {
    std::ifstream in(opt.Replay, std::ios::binary);
    if (!in)
    {
      std::fprintf(stderr, "%s: cannot read %s\n", name, opt.Replay.c_str());
      return 2;
    }
    const std::string input((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bool accepted = false;
    detail::CurrentInput = 0;
    call(input, accepted);
    std::printf("%s: %s: %s\n", name, opt.Replay.c_str(), accepted ? "accepted" : "rejected");
    for (const auto& f : detail::Failures())
      std::printf("  FAIL %s\n", f.c_str());
    return detail::Failures().empty() ? 0 : 1;
  }
  // Every seed must parse: they are valid inputs, the oracles' baseline.
  for (size_t i = 0; i < seeds.size(); ++i)
  {
    bool accepted = false;
    call(seeds[i], accepted);
    if (!accepted)
      Fail("seed " + std::to_string(i) + " is rejected: '" + detail::Escape(seeds[i]) + "'");
  }
  Mutator m(opt.Seed, std::move(seeds), std::move(dictionary));
  std::uint64_t accepted = 0;
  size_t longest = 0;
  for (std::uint64_t i = 0; i < opt.Iterations; ++i)
  {
    const std::string input = m.Next();
    if (opt.Dump >= 0)
    {
      if (static_cast<std::int64_t>(i) == opt.Dump)
      {
        std::ofstream(opt.DumpFile, std::ios::binary) << input;
        std::printf(
          "%s: input %lld written to %s\n", name, static_cast<long long>(i), opt.DumpFile.c_str());
        return 0;
      }
      continue;
    }
    detail::CurrentInput = static_cast<std::int64_t>(i);
    longest = std::max(longest, input.size());
    bool ok = false;
    call(input, ok);
    accepted += ok ? 1 : 0;
  }
  detail::CurrentInput = -1;
  const double n = static_cast<double>(std::max<std::uint64_t>(opt.Iterations, 1));
  std::printf("%s: %llu inputs (seed %llu, longest %zu bytes): %llu accepted (%.1f %%), %llu "
              "rejected\n",
    name, static_cast<unsigned long long>(opt.Iterations),
    static_cast<unsigned long long>(opt.Seed), longest, static_cast<unsigned long long>(accepted),
    100.0 * static_cast<double>(accepted) / n,
    static_cast<unsigned long long>(opt.Iterations - accepted));
  if (opt.Iterations >= 1000)
  {
    if (static_cast<double>(accepted) < minAccepted * n)
      Fail("only " + std::to_string(accepted) + " inputs accepted: the mutants do not reach " +
        "the success path (minimum " + std::to_string(minAccepted * 100) + " %)");
    if (static_cast<double>(opt.Iterations - accepted) < minRejected * n)
      Fail("only " + std::to_string(opt.Iterations - accepted) +
        " inputs rejected: the mutants do not reach the error paths");
  }
  for (const auto& f : detail::Failures())
    std::printf("  FAIL %s\n", f.c_str());
  return detail::Failures().empty() ? 0 : 1;
}

// ---- oracles of the CSV table readers (rows of numbers, time first) ----
/// A table's rows as numbers (each row the same columns, time first).
using CsvTable = std::vector<std::vector<double>>;

/// Data lines of a CSV text, counted independently of the reader: lines with
/// something besides blanks (space, tab, CR), and not '#' comments when
/// `comments`, less the header.
inline size_t CsvDataLines(const std::string& text, bool comments)
{
  size_t n = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
  {
    const size_t b = line.find_first_not_of(" \t\r");
    if (b != std::string::npos && !(comments && line[b] == '#'))
      ++n;
  }
  return n ? n - 1 : 0; // the first is the header
}

/// The header, then every row printed at round-trip precision (%.17g).
inline std::string CsvText(const std::string& header, const CsvTable& rows)
{
  std::string s = header + "\n";
  for (const auto& row : rows)
  {
    for (size_t c = 0; c < row.size(); ++c)
    {
      char b[32];
      std::snprintf(b, sizeof(b), "%s%.17g", c ? "," : "", row[c]);
      s += b;
    }
    s += "\n";
  }
  return s;
}

/// What a rejection must be: a reason, and the reader's state as it was.
inline void CheckRejected(const std::string& why, bool unchanged, const char* state)
{
  if (why.empty())
    Fail("rejected without an error");
  if (!unchanged)
    Fail(std::string("a rejected text changed ") + state);
}

/// What an accepted table must be: one `item` (row, sample) per data line of
/// `text` (CsvDataLines) and at least `minRows`, every value finite, the
/// time (column 0) strictly increasing.
inline void CheckAcceptedTable(
  const std::string& text, bool comments, const CsvTable& rows, size_t minRows, const char* item)
{
  const size_t lines = CsvDataLines(text, comments);
  if (rows.size() != lines || rows.size() < minRows)
    Fail(
      std::to_string(rows.size()) + " " + item + "s from " + std::to_string(lines) + " data lines");
  for (size_t i = 0; i < rows.size(); ++i)
  {
    const std::string at = std::string(item) + " " + std::to_string(i);
    for (double v : rows[i])
      if (!std::isfinite(v))
      {
        Fail(at + " is not finite");
        break;
      }
    if (i && !(rows[i][0] > rows[i - 1][0]))
      Fail(at + ": time does not increase");
  }
}

/// The rows printed again (by the reader's writer or CsvText) must read back
/// into the same rows: `readBack` says whether they parsed, `why` why not.
inline void CheckReadsBack(bool readBack, bool same, const std::string& why, const char* items)
{
  if (!readBack || !same)
    Fail(std::string("the ") + items + " printed again do not read back: " + why);
}

/// The whole of a file as bytes (for seeds from the source tree); exits 2 if
/// it cannot be read.
inline std::string ReadFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    std::fprintf(stderr, "fuzz: cannot read seed file %s\n", path.c_str());
    std::exit(2);
  }
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
} // namespace hss::fuzz

#endif
