// Collision detection kernel: see hssCollisionKernel.h.
//
// Data layout per object (rebuilt only when the object changed):
//  - per tet (by slot: its id, or its position in cluster order): its AABB,
//    its hierarchy level (or the uniform level), a flag for degenerate tets;
//  - a hash table of `Bucket`s (time stamp, first entry, count) over the
//    entries, filled by a counting sort and stored one array per field
//    (EntryArrays). A bucket whose stamp is not the current one is empty, so
//    the table is never cleared between steps;
//  - an entry is (the tet's AABB clipped to the cell and quantised to 1/256
//    of it in bytes, level, tet) for one cell of the tet: 12 bytes. A vertex
//    quantised in the cell it looks up accepts an entry of its own level
//    whose box holds it; quantisation is monotone, so that box holds it
//    whenever the tet's AABB does. A tet's entries in one bucket are
//    adjacent (written tet by tet) or, in sorted buckets, merged into one,
//    so a repeat of the tet just accepted is skipped and hash collisions or
//    the several cells of one tet never report a (vertex, tet) pair twice.
//    The narrow phase is exact, so the boxes only need to be conservative;
//  - for a changed object, only the tets its partners' vertices can reach
//    are hashed (clusters of tets, or per-point outcodes, then an occupancy
//    grid of those vertices); a grid of the cells the hashed AABBs cover
//    lets a vertex elsewhere skip every lookup.

// Narrow phase, the face rule: each face's plane test is evaluated with the
// face's three point ids in ascending order, d = n . (p - a) with
// n = (b - a) x (c - a). Two tets sharing a face evaluate the very same
// floating-point expression and read its sign in opposite ways, so one and
// only one of them accepts a point near or on that face. A point exactly on
// the plane (d == 0) is decided as if it were moved by (e, e^2, e^3) for an
// infinitesimal e > 0: by the sign of n.x, else n.y, else n.z. Where the
// arithmetic is exact (e.g. points and vertices on a dyadic grid), this also
// puts a point on an edge or a vertex shared by many tets in exactly one of
// them. The test uses signs only, so it is independent of the scene's scale
// (no absolute tolerance); degenerate tets are recognised relative to their
// size (|6V| <= 1e-12 L^3) and skipped.

#include "hssCollisionKernel.h"

#include <vtkSMPThreadLocal.h>
#include <vtkSMPTools.h>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define HSS_COLLISION_SSE2 1
#else
#define HSS_COLLISION_SSE2 0
#endif
// For the per-vertex lookup, called once from the query loop: kept inline
// there whatever its size.
#if defined(__GNUC__)
#define HSS_COLLISION_INLINE inline __attribute__((always_inline))
#define HSS_COLLISION_NOINLINE __attribute__((noinline))
#else
#define HSS_COLLISION_INLINE inline
#define HSS_COLLISION_NOINLINE
#endif

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <type_traits>
#include <unordered_map>

namespace hss::collision
{
namespace
{
using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Four large primes for the cell hash; the first and third are Teschner et
// al.'s, the second is the prime next to their 19349663 (which is 41 * 471943).
constexpr std::uint64_t P1 = 73856093ULL;
constexpr std::uint64_t P2 = 19349669ULL;
constexpr std::uint64_t P3 = 83492791ULL;
constexpr std::uint64_t P4 = 67867979ULL;

// Cell indices must stay well inside int64.
constexpr double MaxCellIndex = 4.0e18;
// A uniform cell range per axis is packed into 10 bits of an entry.
constexpr std::int64_t MaxCellsPerAxis = 1024;

bool IsPrime(std::uint64_t n)
{
  if (n < 2)
  {
    return false;
  }
  if (n % 2 == 0)
  {
    return n == 2;
  }
  for (std::uint64_t d = 3; d * d <= n; d += 2)
  {
    if (n % d == 0)
    {
      return false;
    }
  }
  return true;
}

std::uint64_t NextPrime(std::uint64_t n)
{
  n = std::max<std::uint64_t>(n, 2);
  while (!IsPrime(n))
  {
    ++n;
  }
  return n;
}

/// Exact x mod n with two multiplications instead of a division.
struct FastMod
{
  std::uint64_t N = 1;
  std::uint64_t M = std::numeric_limits<std::uint64_t>::max(); // floor((2^64 - 1) / N)
  void Set(std::uint64_t n)
  {
    this->N = std::max<std::uint64_t>(n, 1);
    this->M = std::numeric_limits<std::uint64_t>::max() / this->N;
  }
  std::uint64_t operator()(std::uint64_t x) const
  {
    // x M / 2^64 > x / N - 1, so q >= floor(x / N) - 1 and r < 2 N: one
    // correction, without a branch (bucket ids are unpredictable). Holds
    // for N = 1 too (M = 2^64 - 1 gives q = x - 1 or 0).
    const auto q = static_cast<std::uint64_t>((static_cast<unsigned __int128>(x) * this->M) >> 64);
    const std::uint64_t r = x - q * this->N;
    return std::min(r, r - this->N); // r - N wraps around when r < N
  }
};

inline std::uint64_t CellHash(std::int64_t x, std::int64_t y, std::int64_t z, std::int64_t l)
{
  return (static_cast<std::uint64_t>(x) * P1) ^ (static_cast<std::uint64_t>(y) * P2) ^
    (static_cast<std::uint64_t>(z) * P3) ^ (static_cast<std::uint64_t>(l) * P4);
}

/// The cell size of a level: 2^level for the hierarchy; the uniform grid
/// uses one special level with its own size.
struct Grid
{
  double Size = 1.0;
  double Inverse = 1.0;
  bool PowerOfTwo = true;
  /// x in cell units. For powers of two, x * 2^-l is exact; otherwise
  /// divide (correctly rounded, hence monotone).
  double Scaled(double x) const { return this->PowerOfTwo ? x * this->Inverse : x / this->Size; }
  /// floor(x / size) for |x / size| < 2^62 (checked when tets are hashed).
  std::int64_t Cell(double x) const { return FloorToInt(this->Scaled(x)); }
  static std::int64_t FloorToInt(double y)
  {
    const auto i = static_cast<std::int64_t>(y); // truncates towards zero
    return static_cast<double>(i) > y ? i - 1 : i;
  }
};

constexpr int UniformLevel = std::numeric_limits<std::int16_t>::min();

/// 2^e, exactly, without a library call for the normal range.
inline double Pow2(int e)
{
  if (e >= -1022 && e <= 1023)
  {
    const std::uint64_t bits = static_cast<std::uint64_t>(e + 1023) << 52;
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  return std::ldexp(1.0, e);
}

inline Grid LevelGrid(int level, double uniformSize)
{
  Grid g;
  if (level == UniformLevel)
  {
    g.Size = uniformSize;
    g.Inverse = 1.0 / uniformSize;
    g.PowerOfTwo = false;
  }
  else if (level >= -1022 && level <= 1022)
  {
    // Both powers are normal: their bits directly, one range test.
    const std::uint64_t size = static_cast<std::uint64_t>(level + 1023) << 52;
    const std::uint64_t inverse = static_cast<std::uint64_t>(1023 - level) << 52;
    std::memcpy(&g.Size, &size, sizeof size);
    std::memcpy(&g.Inverse, &inverse, sizeof inverse);
  }
  else
  {
    g.Size = Pow2(level);
    g.Inverse = Pow2(-level);
  }
  return g;
}

/// l = ceil(log2 s) for s > 0.
int LevelOf(double s)
{
  std::uint64_t bits;
  std::memcpy(&bits, &s, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  if (biased == 0 || biased == 0x7ff)
  {
    int e = 0;
    const double m = std::frexp(s, &e); // subnormal: s = m * 2^e, m in [0.5, 1)
    return m == 0.5 ? e - 1 : e;
  }
  // s = 1.f * 2^(biased - 1023): ceil(log2 s) is that exponent, plus one when f > 0.
  const bool exactPower = (bits & ((std::uint64_t(1) << 52) - 1)) == 0;
  return exactPower ? biased - 1023 : biased - 1022;
}

struct Box
{
  double Lo[3];
  double Hi[3];
};

inline bool Overlap(const Box& a, const Box& b)
{
  return a.Lo[0] <= b.Hi[0] && b.Lo[0] <= a.Hi[0] && a.Lo[1] <= b.Hi[1] && b.Lo[1] <= a.Hi[1] &&
    a.Lo[2] <= b.Hi[2] && b.Lo[2] <= a.Hi[2];
}

inline bool Contains(const Box& b, const double* p)
{
  return p[0] >= b.Lo[0] && p[0] <= b.Hi[0] && p[1] >= b.Lo[1] && p[1] <= b.Hi[1] &&
    p[2] >= b.Lo[2] && p[2] <= b.Hi[2];
}

void EmptyBox(Box& b)
{
  for (int k = 0; k < 3; ++k)
  {
    b.Lo[k] = std::numeric_limits<double>::infinity();
    b.Hi[k] = -std::numeric_limits<double>::infinity();
  }
}

// Box unions with minpd/maxpd where SSE2 is there: the compiler keeps
// std::min/max of doubles as compare-and-branch, which points and boxes in
// no particular order mispredict.
#if HSS_COLLISION_SSE2
inline void GrowLoHi(Box& b, const double* lo, const double* hi)
{
  _mm_storeu_pd(b.Lo, _mm_min_pd(_mm_loadu_pd(b.Lo), _mm_loadu_pd(lo)));
  _mm_storeu_pd(b.Hi, _mm_max_pd(_mm_loadu_pd(b.Hi), _mm_loadu_pd(hi)));
  _mm_store_sd(b.Lo + 2, _mm_min_sd(_mm_load_sd(b.Lo + 2), _mm_load_sd(lo + 2)));
  _mm_store_sd(b.Hi + 2, _mm_max_sd(_mm_load_sd(b.Hi + 2), _mm_load_sd(hi + 2)));
}
#else
inline void GrowLoHi(Box& b, const double* lo, const double* hi)
{
  for (int k = 0; k < 3; ++k)
  {
    b.Lo[k] = std::min(b.Lo[k], lo[k]);
    b.Hi[k] = std::max(b.Hi[k], hi[k]);
  }
}
#endif

void Grow(Box& b, const Box& o)
{
  GrowLoHi(b, o.Lo, o.Hi);
}

/// Grows b to hold point p (finite coordinates).
inline void GrowPoint(Box& b, const double* p)
{
  GrowLoHi(b, p, p);
}

/// The AABB of points a, b, c, d.
Box TetBox(const double* a, const double* b, const double* c, const double* d)
{
  Box box;
#if HSS_COLLISION_SSE2
  // minpd/maxpd over x, y and then z (the compiler keeps std::min of a list
  // as compare-and-branch, unpredictable here).
  const auto lo2 = [](const double* p) { return _mm_loadu_pd(p); };
  const __m128d xy0 = _mm_min_pd(_mm_min_pd(lo2(a), lo2(b)), _mm_min_pd(lo2(c), lo2(d)));
  const __m128d xy1 = _mm_max_pd(_mm_max_pd(lo2(a), lo2(b)), _mm_max_pd(lo2(c), lo2(d)));
  _mm_storeu_pd(box.Lo, xy0);
  _mm_storeu_pd(box.Hi, xy1);
  const auto z = [](const double* p) { return _mm_load_sd(p + 2); };
  _mm_store_sd(box.Lo + 2, _mm_min_sd(_mm_min_sd(z(a), z(b)), _mm_min_sd(z(c), z(d))));
  _mm_store_sd(box.Hi + 2, _mm_max_sd(_mm_max_sd(z(a), z(b)), _mm_max_sd(z(c), z(d))));
#else
  for (int k = 0; k < 3; ++k)
  {
    box.Lo[k] = std::min({ a[k], b[k], c[k], d[k] });
    box.Hi[k] = std::max({ a[k], b[k], c[k], d[k] });
  }
#endif
  return box;
}

/// The longest side of a box.
inline double LongestSide(const Box& b)
{
  return std::max({ b.Hi[0] - b.Lo[0], b.Hi[1] - b.Lo[1], b.Hi[2] - b.Lo[2] });
}

struct Bucket
{
  std::uint32_t Stamp = 0;
  std::uint32_t Begin = 0;
  std::uint32_t Count = 0;
  /// In a sorted bucket: no entry is wider in x (Hi.x - Lo.x, in 1/256 cells).
  std::uint32_t Width = 255;
};

/// Where x lies in cell `cell` of a grid, in 1/256 of the cell, clamped to
/// 0..255, from x's scaled coordinate (Grid::Scaled): floor(256 scaled) -
/// 256 cell, exactly (scaling by 256 is exact). Monotone in x, and the build
/// and the query compute it alike, so x <= y implies Quant(x) <= Quant(y). On
/// a power-of-two grid it is the low byte of floor(x 2^(8 - l)), which the
/// hierarchy's query derives for all levels from one fixed-point coordinate
/// (ObjectTable::FixedQuery). For |scaled| >= 2^52 scaled is an integer;
/// a NaN gives 0.
inline std::uint8_t Quant(double scaled, std::int64_t cell)
{
  if (std::abs(scaled) < 0x1p52)
  {
    // Clamped without branches (where a box edge falls in its cell is
    // unpredictable).
    const std::int64_t f = Grid::FloorToInt(scaled * 256.0) - cell * 256;
    return static_cast<std::uint8_t>(std::min<std::int64_t>(std::max<std::int64_t>(f, 0), 255));
  }
  return scaled > static_cast<double>(cell) ? 255 : 0;
}

/// floor(scaled) and Quant(scaled, floor(scaled)) from one floor of
/// 256 scaled.
inline std::int64_t CellAndQuant(double scaled, std::uint8_t& q)
{
  if (std::abs(scaled) < 0x1p52)
  {
    const std::int64_t f = Grid::FloorToInt(scaled * 256.0);
    q = static_cast<std::uint8_t>(f & 255);
    return f >> 8; // floor(floor(256 s) / 256) = floor(s)
  }
  const std::int64_t cell = Grid::FloorToInt(scaled);
  q = Quant(scaled, cell);
  return cell;
}

/// One (tet, cell) entry: the tet's AABB clipped to the cell, quantised to
/// 1/256 of the cell (rounded outwards by construction: Quant is monotone),
/// its level and its id. For a vertex in that cell, Lo <= Quant(p) <= Hi
/// holds whenever the AABB holds p; for entries of other cells sharing the
/// bucket the test may pass falsely, and the exact narrow phase rejects them.
struct Entry
{
  std::uint8_t Lo[3];
  std::uint8_t Hi[3];
  std::int16_t Level;
  std::uint32_t Tet;
};
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the collision kernel packs entries as little-endian words"
#endif
static_assert(offsetof(Entry, Hi) == 3 && offsetof(Entry, Level) == 6 &&
    offsetof(Entry, Tet) == 8 && sizeof(Entry) == 12,
  "pass 2 writes an entry's Lo, Hi and Level as one little-endian word");

/// The entries of a table in bucket order, one array per field, so that a
/// bucket scan tests sixteen entries with a few SSE2 instructions. Each
/// array has 15 readable elements of padding past the end.
struct EntryArrays
{
  std::vector<std::uint8_t> Lo[3];
  std::vector<std::uint8_t> Hi[3];
  std::vector<std::int16_t> Level;
  std::vector<std::uint32_t> Tet;
  size_t Size = 0;

  void Resize(size_t n)
  {
    this->Size = n;
    for (int k = 0; k < 3; ++k)
    {
      this->Lo[k].resize(n + 15, 255);
      this->Hi[k].resize(n + 15, 0);
    }
    this->Level.resize(n + 15, 0);
    this->Tet.resize(n + 15, 0);
  }
  /// Raw pointers to the arrays, for filling them: the byte stores may
  /// alias anything, so through the vectors each store would reload them.
  struct Writer
  {
    std::uint8_t* Lo[3];
    std::uint8_t* Hi[3];
    std::int16_t* Level;
    std::uint32_t* Tet;
    void Set(size_t i, const Entry& e) const
    {
      for (int k = 0; k < 3; ++k)
      {
        this->Lo[k][i] = e.Lo[k];
        this->Hi[k][i] = e.Hi[k];
      }
      this->Level[i] = e.Level;
      this->Tet[i] = e.Tet;
    }
  };
  Writer Write()
  {
    return { { this->Lo[0].data(), this->Lo[1].data(), this->Lo[2].data() },
      { this->Hi[0].data(), this->Hi[1].data(), this->Hi[2].data() }, this->Level.data(),
      this->Tet.data() };
  }
};

/// Writes the entries of one tet spanning at most two cells per axis (SX,
/// SY, SZ: whether it spans two on x, y, z), from each axis's entry words
/// and hash parts per cell index (see Build's pass 2), at `out` onwards.
struct EntrySink
{
  Entry* Entries;
  std::uint32_t* Buckets;
  FastMod Mod;
  std::uint32_t Tet;
  /// One straight-line body per pattern (bit k: axis k spans two cells):
  /// a tet costs one indirect jump, not a loop of 1-8 turns with its cell
  /// indices decoded from the counter.
  HSS_COLLISION_INLINE void Write(unsigned pattern, const std::uint64_t (&word)[3][2],
    const std::uint64_t (&part)[3][2], std::uint32_t out) const
  {
    // clang-format off
    switch (pattern)
    {
      case 0: this->Cells<0, 0, 0>(word, part, out); break;
      case 1: this->Cells<1, 0, 0>(word, part, out); break;
      case 2: this->Cells<0, 1, 0>(word, part, out); break;
      case 3: this->Cells<1, 1, 0>(word, part, out); break;
      case 4: this->Cells<0, 0, 1>(word, part, out); break;
      case 5: this->Cells<1, 0, 1>(word, part, out); break;
      case 6: this->Cells<0, 1, 1>(word, part, out); break;
      default: this->Cells<1, 1, 1>(word, part, out); break;
    }
    // clang-format on
  }
  template<unsigned SX, unsigned SY, unsigned SZ>
  HSS_COLLISION_INLINE void Cells(
    const std::uint64_t (&word)[3][2], const std::uint64_t (&part)[3][2], std::uint32_t out) const
  {
    for (unsigned iz = 0; iz <= SZ; ++iz)
    {
      for (unsigned iy = 0; iy <= SY; ++iy)
      {
        const std::uint64_t wyz = word[1][iy] | word[2][iz];
        const std::uint64_t pyz = part[1][iy] ^ part[2][iz];
        for (unsigned ix = 0; ix <= SX; ++ix)
        {
          const std::uint64_t bits = word[0][ix] | wyz;
          std::memcpy(&this->Entries[out], &bits, sizeof bits);
          this->Entries[out].Tet = this->Tet;
          this->Buckets[out++] = static_cast<std::uint32_t>(this->Mod(part[0][ix] ^ pyz));
        }
      }
    }
  }
};

/// The number of cells of grid `g` that box `b` overlaps, or 0 when they
/// cannot be counted (then `why`, if given, says why after the tet's id).
HSS_COLLISION_INLINE std::uint32_t CellCount(const Box& b, const Grid& g, std::string* why)
{
  std::uint32_t cells = 1;
  for (int k = 0; k < 3; ++k)
  {
    const double slo = g.Scaled(b.Lo[k]);
    const double shi = g.Scaled(b.Hi[k]);
    if (!(std::abs(slo) < MaxCellIndex && std::abs(shi) < MaxCellIndex))
    {
      if (why)
      {
        *why = ": coordinates too large for its cell size (cell index beyond 4e18)";
      }
      return 0;
    }
    const std::int64_t span = Grid::FloorToInt(shi) - Grid::FloorToInt(slo) + 1;
    if (span > MaxCellsPerAxis)
    {
      if (why)
      {
        char size[32];
        std::snprintf(size, sizeof size, "%g", g.Size);
        *why = " spans " + std::to_string(span) + " cells per axis at cell size " + size +
          " m (limit " + std::to_string(MaxCellsPerAxis) + "): choose a larger cell size";
      }
      return 0;
    }
    cells *= static_cast<std::uint32_t>(span);
  }
  return cells;
}

/// Calls accept(tet) for each entry in [begin, begin + count) of level
/// `level` whose quantised box holds q (Quant of the vertex in the cell
/// looked up), skipping a repeat of the tet accepted just before (a tet's
/// entries in one bucket are adjacent, or merged in a sorted bucket).
/// Branch-free over the entries, sixteen at a time with SSE2: most of a
/// bucket's entries miss, in no predictable pattern. With `sorted` (the
/// bucket's entries ascend in Lo.x and none is wider than `width`), the scan
/// starts at the first entry with Lo.x >= q.x - width and stops at the first
/// block starting beyond q.x.
template<typename F>
inline void ScanBucket(const EntryArrays& en, std::uint32_t begin, std::uint32_t count, int level,
  const std::uint8_t q[3], bool sorted, std::uint32_t width, F&& accept)
{
  std::uint32_t prev = std::numeric_limits<std::uint32_t>::max();
  const std::uint32_t end = begin + count;
  if (sorted && count > 16 && q[0] > width)
  {
    // An entry with Lo.x < q.x - width has Hi.x < q.x.
    const std::uint8_t* lo = en.Lo[0].data();
    const auto from = static_cast<std::uint8_t>(q[0] - width);
    begin = static_cast<std::uint32_t>(std::lower_bound(lo + begin, lo + end, from) - lo);
  }
#if HSS_COLLISION_SSE2
  const __m128i qx = _mm_set1_epi8(static_cast<char>(q[0]));
  const __m128i qy = _mm_set1_epi8(static_cast<char>(q[1]));
  const __m128i qz = _mm_set1_epi8(static_cast<char>(q[2]));
  const __m128i lv = _mm_set1_epi16(static_cast<std::int16_t>(level));
  const auto load = [](const void* p)
  { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  // lo <= q <= hi, unsigned bytes: max(lo, q) == q and max(q, hi) == hi.
  const auto within = [&load](const std::uint8_t* lo, const std::uint8_t* hi, __m128i v)
  {
    return _mm_and_si128(_mm_cmpeq_epi8(_mm_max_epu8(load(lo), v), v),
      _mm_cmpeq_epi8(_mm_max_epu8(v, load(hi)), load(hi)));
  };
  const auto block = [&](std::uint32_t i, unsigned lanes)
  {
    __m128i in = _mm_and_si128(within(&en.Lo[0][i], &en.Hi[0][i], qx),
      _mm_and_si128(
        within(&en.Lo[1][i], &en.Hi[1][i], qy), within(&en.Lo[2][i], &en.Hi[2][i], qz)));
    const __m128i levels = _mm_packs_epi16(
      _mm_cmpeq_epi16(load(&en.Level[i]), lv), _mm_cmpeq_epi16(load(&en.Level[i + 8]), lv));
    in = _mm_and_si128(in, levels);
    unsigned bits = static_cast<unsigned>(_mm_movemask_epi8(in)) & lanes;
    while (bits)
    {
      const std::uint32_t t = en.Tet[i + static_cast<std::uint32_t>(__builtin_ctz(bits))];
      bits &= bits - 1;
      if (t != prev)
      {
        prev = t;
        accept(t);
      }
    }
  };
  std::uint32_t i = begin;
  for (; i + 16 <= end; i += 16)
  {
    block(i, 0xffffU);
    if (sorted && en.Lo[0][i + 15] > q[0])
    {
      return;
    }
  }
  if (i < end)
  {
    block(i, (1U << (end - i)) - 1U); // lanes past the bucket masked out
  }
#else
  for (std::uint32_t i = begin; i < end; ++i)
  {
    if (sorted && en.Lo[0][i] > q[0])
    {
      return;
    }
    const int in = static_cast<int>(q[0] >= en.Lo[0][i]) & static_cast<int>(q[0] <= en.Hi[0][i]) &
      static_cast<int>(q[1] >= en.Lo[1][i]) & static_cast<int>(q[1] <= en.Hi[1][i]) &
      static_cast<int>(q[2] >= en.Lo[2][i]) & static_cast<int>(q[2] <= en.Hi[2][i]) &
      static_cast<int>(en.Level[i] == level);
    if (in && en.Tet[i] != prev)
    {
      prev = en.Tet[i];
      accept(prev);
    }
  }
#endif
}

/// Where a tet's cells lie, found when they are counted (pass 1) and read
/// when its entries are written (pass 2): per axis the first cell and the
/// Quant of the box's ends in their own cells, and whether the box spans two
/// cells on that axis (bit k of Two). Two = General: more than two on an
/// axis or coordinates beyond 2^52 cells; pass 2 then works them out again.
struct TetSpan
{
  static constexpr std::uint8_t General = 0x80;
  std::int64_t Lo[3];
  std::uint8_t QLo[3];
  std::uint8_t QHi[3];
  std::uint8_t Two;
};

/// CellCount(b, g, nullptr), filling `span` as well: the same counts, with
/// the cells and the quantised ends from one floor of 256 scaled per end
/// (CellAndQuant's, exactly).
HSS_COLLISION_INLINE std::uint32_t CountCells(const Box& b, const Grid& g, TetSpan& span)
{
  double scaled[6]; // of Lo[0..2], Hi[0..2]
  double most = 0;  // the largest |scaled| (points are finite: Validate)
  for (int k = 0; k < 3; ++k)
  {
    scaled[k] = g.Scaled(b.Lo[k]);
    scaled[3 + k] = g.Scaled(b.Hi[k]);
    most = std::max(most, std::max(std::abs(scaled[k]), std::abs(scaled[3 + k])));
  }
  if (!(most < 0x1p52))
  {
    span.Two = TetSpan::General;
    return CellCount(b, g, nullptr);
  }
  std::int64_t f[6]; // floor(256 scaled)
#if HSS_COLLISION_SSE2
  if (most < 0x1p22)
  {
    // |256 scaled| < 2^30: truncated in 32 bits two at a time, less one
    // where that rounded up (FloorToInt's steps, lane by lane).
    for (int i = 0; i < 6; i += 2)
    {
      const __m128d v = _mm_mul_pd(_mm_loadu_pd(scaled + i), _mm_set1_pd(256.0));
      const __m128i t = _mm_cvttpd_epi32(v);
      const __m128i up = _mm_castpd_si128(_mm_cmpgt_pd(_mm_cvtepi32_pd(t), v));
      const __m128i fl = _mm_add_epi32(t, _mm_shuffle_epi32(up, _MM_SHUFFLE(3, 3, 2, 0)));
      f[i] = _mm_cvtsi128_si32(fl);
      f[i + 1] = _mm_cvtsi128_si32(_mm_shuffle_epi32(fl, 1));
    }
  }
  else
#endif
  {
    for (int i = 0; i < 6; ++i)
    {
      f[i] = Grid::FloorToInt(scaled[i] * 256.0);
    }
  }
  std::int64_t n[3]; // cells per axis, less one (>= 0: Hi >= Lo, Quant monotone)
  unsigned two = 0;
  std::uint64_t wide = 0; // non-zero when an axis has more than two cells
  for (int k = 0; k < 3; ++k)
  {
    const std::int64_t fl = f[k];
    const std::int64_t fh = f[3 + k];
    const std::int64_t lo = fl >> 8;
    n[k] = (fh >> 8) - lo;
    span.Lo[k] = lo;
    span.QLo[k] = static_cast<std::uint8_t>(fl & 255);
    span.QHi[k] = static_cast<std::uint8_t>(fh & 255);
    two |= static_cast<unsigned>(n[k] == 1) << k;
    wide |= static_cast<std::uint64_t>(n[k]) >> 1;
  }
  if (wide == 0)
  {
    span.Two = static_cast<std::uint8_t>(two);
    return 1U << ((two & 1U) + ((two >> 1) & 1U) + (two >> 2));
  }
  span.Two = TetSpan::General;
  std::uint32_t cells = 1;
  for (int k = 0; k < 3; ++k)
  {
    if (n[k] >= MaxCellsPerAxis)
    {
      return 0;
    }
    cells *= static_cast<std::uint32_t>(n[k] + 1);
  }
  return cells;
}

struct LevelInfo
{
  int Level;
  Box Bounds; // union of the AABBs of the tets at this level
  Grid Cells; // the level's grid (LevelGrid), made once per build
};

/// Which cells of a grid (at most 64^3) over a region hold queried
/// vertices. A tet whose AABB covers no occupied cell cannot contain a
/// queried vertex. The cell of x is floor((x - lo) * n / extent), clamped:
/// monotone in x, so a vertex inside a box has its cell inside the box's
/// cell range. For the region of interest, cells are a fraction of the
/// hashed object's tets (ReachedCellShare): the finer they are, the fewer
/// tets are hashed that no vertex can be in, while a tet's AABB still
/// spans at most four cells per axis, which the test reads without loops.
struct Occupancy
{
  static constexpr int Max = 64;
  double Lo[3] = { 0, 0, 0 };
  double Inv[3] = { 0, 0, 0 };
  int N[3] = { 1, 1, 1 };
  Box Region = { { 0, 0, 0 }, { -1, -1, -1 } };
  std::uint64_t Rows[Max * Max] = {}; // bit x of row y + N[1] z
  std::vector<std::uint64_t> Pairs;   // Pair(): rows OR-ed along y, z and both
  bool Paired = false;
  // Lo, Inv and N - 1 for the six ends of a box (Lo[3], Hi[3]): BoxCells.
  alignas(16) double Lo6[6] = {};
  alignas(16) double Inv6[6] = {};
  alignas(16) double Top6[6] = {};

  /// `cell`: the wanted cell size (<= 0: the finest grid). An empty region
  /// gets one cell, which covers nothing (so it costs one row to clear).
  void Reset(const Box& region, double cell)
  {
    this->Region = region;
    const bool empty = !(
      region.Lo[0] <= region.Hi[0] && region.Lo[1] <= region.Hi[1] && region.Lo[2] <= region.Hi[2]);
    for (int k = 0; k < 3; ++k)
    {
      const double extent = region.Hi[k] - region.Lo[k];
      const double want = empty ? 1.0 : (cell > 0 ? std::ceil(extent / cell) : Max);
      this->N[k] = want >= Max ? Max : (want >= 1 ? static_cast<int>(want) : 1);
      this->Lo[k] = region.Lo[k];
      const double inv = this->N[k] / extent;
      this->Inv[k] = extent > 0 && std::isfinite(inv) ? inv : 0.0;
    }
    for (int i = 0; i < 6; ++i) // the axes of a box's Lo[3], Hi[3]
    {
      this->Lo6[i] = this->Lo[i % 3];
      this->Inv6[i] = this->Inv[i % 3];
      this->Top6[i] = static_cast<double>(this->N[i % 3] - 1);
    }
    std::fill(this->Rows, this->Rows + this->N[1] * this->N[2], 0U);
    this->Paired = false;
  }
  int Cell(int k, double x) const
  {
    const double c = (x - this->Lo[k]) * this->Inv[k];
#if HSS_COLLISION_SSE2
    // Clamped to 0..N-1 without branches; a NaN becomes 0 (maxsd returns
    // its second operand then).
    const __m128d v = _mm_min_sd(
      _mm_max_sd(_mm_set_sd(c), _mm_setzero_pd()), _mm_set_sd(static_cast<double>(this->N[k] - 1)));
    return _mm_cvttsd_si32(v);
#else
    if (!(c > 0))
    {
      return 0;
    }
    return c >= this->N[k] ? this->N[k] - 1 : static_cast<int>(c);
#endif
  }
  int Row(const double* p) const
  {
    return this->Cell(1, p[1]) + this->N[1] * this->Cell(2, p[2]);
  }
  /// The region and its marked cells: p inside the region, in a marked cell.
  bool Covers(const double* p) const
  {
    for (int k = 0; k < 3; ++k)
    {
      if (!(p[k] >= this->Region.Lo[k] && p[k] <= this->Region.Hi[k]))
      {
        return false;
      }
    }
    return (this->Rows[this->Row(p)] >> this->Cell(0, p[0])) & 1U;
  }
  /// Marks every cell.
  void MarkAll()
  {
    std::fill(this->Rows, this->Rows + this->N[1] * this->N[2], ~std::uint64_t(0));
  }
  void Mark(const double* p)
  {
    this->Rows[this->Row(p)] |= std::uint64_t(1) << this->Cell(0, p[0]);
  }
  /// The bits of cells x0..x1 (0 <= x0 <= x1 < 64) of a row.
  static std::uint64_t RowMask(int x0, int x1)
  {
    // 2 << 63 wraps to 0, so x1 = 63 gives every bit from x0 up.
    return ((std::uint64_t(2) << x1) - 1U) & ~((std::uint64_t(1) << x0) - 1U);
  }
  /// Calls f on the row words of rows y0..y1 of layers z0..z1. A range of
  /// at most 4 x 4 rows (a tet's AABB) is visited without loops or
  /// branches, the rows of a narrower range more than once, so f must be
  /// idempotent.
  template<typename Word, typename F>
  static void ForRows(Word* rows, int n1, int y0, int y1, int z0, int z1, F&& f)
  {
    if (y1 - y0 <= 3 && z1 - z0 <= 3)
    {
      const int ya = std::min(y0 + 1, y1);
      const int yb = std::min(y0 + 2, y1);
      Word* r[4] = { rows + n1 * z0, rows + n1 * std::min(z0 + 1, z1),
        rows + n1 * std::min(z0 + 2, z1), rows + n1 * z1 };
      for (Word* row : r)
      {
        f(row[y0]);
        f(row[ya]);
        f(row[yb]);
        f(row[y1]);
      }
      return;
    }
    for (int z = z0; z <= z1; ++z)
    {
      for (int y = y0; y <= y1; ++y)
      {
        f(rows[n1 * z + y]);
      }
    }
  }
  /// The cells of a box's ends: c[k] = Cell(k, Lo[k]), c[3 + k] =
  /// Cell(k, Hi[k]), two at a time with SSE2 (the same operations, so the
  /// same cells).
  void BoxCells(const Box& b, int c[6]) const
  {
#if HSS_COLLISION_SSE2
    const double* x = b.Lo; // Lo[3] and Hi[3] are adjacent
    static_assert(offsetof(Box, Hi) == 3 * sizeof(double), "Box is Lo[3], Hi[3]");
    for (int i = 0; i < 6; i += 2)
    {
      const __m128d v = _mm_mul_pd(
        _mm_sub_pd(_mm_loadu_pd(x + i), _mm_load_pd(this->Lo6 + i)), _mm_load_pd(this->Inv6 + i));
      const __m128i n =
        _mm_cvttpd_epi32(_mm_min_pd(_mm_max_pd(v, _mm_setzero_pd()), _mm_load_pd(this->Top6 + i)));
      c[i] = _mm_cvtsi128_si32(n);
      c[i + 1] = _mm_cvtsi128_si32(_mm_shuffle_epi32(n, 1));
    }
#else
    for (int k = 0; k < 3; ++k)
    {
      c[k] = this->Cell(k, b.Lo[k]);
      c[3 + k] = this->Cell(k, b.Hi[k]);
    }
#endif
  }
  /// Marks the cells a box covers.
  void MarkBox(const Box& b)
  {
    int c[6];
    this->BoxCells(b, c);
    const std::uint64_t mask = RowMask(c[0], c[3]);
    ForRows(
      this->Rows, this->N[1], c[1], c[4], c[2], c[5], [mask](std::uint64_t& row) { row |= mask; });
  }
  /// The cells of p packed as x | y << 6 | z << 12 (Max is 64).
  std::uint32_t Packed(const double* p) const
  {
    return static_cast<std::uint32_t>(
      this->Cell(0, p[0]) | (this->Cell(1, p[1]) << 6) | (this->Cell(2, p[2]) << 12));
  }
  /// Whether a marked cell lies in the cell range spanned by four packed
  /// cells (the cell range of the four points' AABB, cells being monotone).
  bool Any(const std::uint32_t c[4]) const
  {
    int lo[3];
    int hi[3];
    for (int k = 0; k < 3; ++k)
    {
      const int a = static_cast<int>((c[0] >> (6 * k)) & 63U);
      const int b = static_cast<int>((c[1] >> (6 * k)) & 63U);
      const int d = static_cast<int>((c[2] >> (6 * k)) & 63U);
      const int e = static_cast<int>((c[3] >> (6 * k)) & 63U);
      lo[k] = std::min(std::min(a, b), std::min(d, e));
      hi[k] = std::max(std::max(a, b), std::max(d, e));
    }
    return this->AnyIn(lo, hi);
  }
  /// Whether a marked cell lies in the cell range of box b (clamped).
  bool AnyBox(const Box& b) const
  {
    int c[6];
    this->BoxCells(b, c);
    return this->AnyIn(c, c + 3);
  }
  /// Makes the paired rows AnyIn reads; Mark and MarkBox must not follow.
  void Pair()
  {
    const int n1 = this->N[1];
    const size_t n = static_cast<size_t>(n1) * static_cast<size_t>(this->N[2]);
    this->Pairs.resize(3 * n);
    std::uint64_t* y = this->Pairs.data(); // rows y and y + 1
    std::uint64_t* z = y + n;              // rows of layers z and z + 1
    std::uint64_t* yz = z + n;             // both
    for (size_t i = 0; i < n; ++i)
    {
      const bool lastY = static_cast<int>(i % static_cast<size_t>(n1)) == n1 - 1;
      y[i] = this->Rows[i] | (lastY ? 0 : this->Rows[i + 1]);
    }
    for (size_t i = 0; i < n; ++i)
    {
      const bool lastZ = i + static_cast<size_t>(n1) >= n;
      z[i] = this->Rows[i] | (lastZ ? 0 : this->Rows[i + static_cast<size_t>(n1)]);
      yz[i] = y[i] | (lastZ ? 0 : y[i + static_cast<size_t>(n1)]);
    }
    this->Paired = true;
  }
  bool AnyIn(const int lo[3], const int hi[3]) const
  {
    if (this->Paired)
    {
      // Rows y0, y0 + 2, ... and y1 - 1 of the rows paired along y cover
      // y0..y1, row y0 alone when y1 = y0; the same along z: the same rows
      // as ForRows reads. At most four rows a side: four words, no loop.
      const int n1 = this->N[1];
      const size_t n = static_cast<size_t>(n1) * static_cast<size_t>(this->N[2]);
      const unsigned pick =
        static_cast<unsigned>(hi[1] > lo[1]) | (static_cast<unsigned>(hi[2] > lo[2]) << 1);
      const std::uint64_t* t = pick == 0 ? this->Rows : this->Pairs.data() + (pick - 1) * n;
      const int ya = std::max(hi[1] - 1, lo[1]);
      const int za = std::max(hi[2] - 1, lo[2]);
      std::uint64_t any =
        t[n1 * lo[2] + lo[1]] | t[n1 * lo[2] + ya] | t[n1 * za + lo[1]] | t[n1 * za + ya];
      if (hi[1] - lo[1] > 3 || hi[2] - lo[2] > 3)
      {
        for (int z = lo[2];; z += 2)
        {
          const std::uint64_t* row = t + n1 * std::min(z, za);
          for (int y = lo[1];; y += 2)
          {
            any |= row[std::min(y, ya)];
            if (y >= ya)
            {
              break;
            }
          }
          if (z >= za)
          {
            break;
          }
        }
      }
      return (any & RowMask(lo[0], hi[0])) != 0;
    }
    std::uint64_t any = 0;
    ForRows(this->Rows, this->N[1], lo[1], hi[1], lo[2], hi[2],
      [&any](std::uint64_t row) { any |= row; });
    return (any & RowMask(lo[0], hi[0])) != 0;
  }
};

/// The cell size of the grid over the region of interest (Occupancy), as
/// a share of the typical tet side. On scene A, 1088 tets have a partner
/// vertex in their AABB; a share of 1 hashes 3899 tets, 0.4 hashes 2388
/// (the hierarchy's entries drop from 14.9k to 9.2k). Much finer, a tet's
/// AABB spans more than four cells per axis and the test loops.
constexpr double ReachedCellShare = 0.4;
/// The same for the grid of the cells the hashed tets' AABBs cover, which
/// lets a vertex elsewhere skip every lookup: at 0.5 against 1, scene A's
/// step runs 1.4 % fewer instructions for either method.
constexpr double NearCellShare = 0.5;
/// A table remade every step marks that grid only when its partner vertices
/// times its levels are at least this many times its hashed tets (MarkNear).
constexpr std::uint64_t NearWorth = 2;

/// A typical tet AABB side of an object: 1.5 (box volume / tets)^(1/3).
double TypicalTetSide(const Box& b, std::int64_t tets)
{
  if (tets <= 0)
  {
    return 0;
  }
  const double e[3] = { b.Hi[0] - b.Lo[0], b.Hi[1] - b.Lo[1], b.Hi[2] - b.Lo[2] };
  const double v = e[0] * e[1] * e[2];
  const double side = v > 0 ? std::cbrt(v / static_cast<double>(tets))
                            : std::max({ e[0], e[1], e[2] }) / std::cbrt(static_cast<double>(tets));
  return std::isfinite(side) ? 1.5 * side : 0.0;
}

/// Everything kept per object between steps.
struct ObjectTable
{
  // The queried vertices sorted by x, kept while the object is unchanged, so
  // that the vertices inside another object's bounds are found quickly.
  std::vector<double> SortedX;
  std::vector<std::uint32_t> SortedIds;
  std::int64_t SortedBegin = 0;
  std::int64_t SortedEnd = 0;

  // The topology whose point ids were last checked (0: not known to stay),
  // and a count of the checks: what is derived from the topology (clusters,
  // point order) is kept while the count is the one it was made for.
  std::uint64_t CheckedTopology = 0;
  std::uint64_t TopologyChecks = 0;
  const std::int64_t* CheckedTets = nullptr;
  std::int64_t CheckedNumberOfTets = -1;
  std::int64_t CheckedNumberOfPoints = -1;

  // Identity of what was hashed, to skip unchanged objects.
  const double* Points = nullptr;
  const std::int64_t* Tets = nullptr;
  std::int64_t NumberOfPoints = -1;
  std::int64_t NumberOfTets = -1;
  std::uint64_t Version = 0;
  std::uint64_t TopologyVersion = 0; // a table of tets that changed in place is stale
  double BuiltCellSize = 0;
  std::uint64_t BuiltTableSize = 0;

  // Clusters of spatially close tets (Morton order of their centroids when
  // the topology was first seen), with the points each cluster uses: a
  // cluster whose points' box misses the region of interest is skipped
  // without looking at its tets. Kept while the topology is.
  // A topology edit (Object::ChangedSince) takes its tets out of their
  // clusters and appends them to clusters of new tets at the end, so a
  // cluster's range may end before the next one starts.
  std::uint64_t ClusterCheck = 0;             // TopologyChecks when made
  std::vector<std::uint32_t> ClusterTet;      // tet ids, cluster by cluster (the positions)
  std::vector<std::uint32_t> ClusterConn;     // their 4 point ids each, in that order
  std::vector<std::uint32_t> ClusterTetStart; // per cluster, its range in ClusterTet
  std::vector<std::uint32_t> ClusterTetEnd;
  std::vector<std::uint32_t> ClusterPoint; // point ids, cluster by cluster
  std::vector<std::uint32_t> ClusterPointStart;
  std::vector<std::uint32_t> ClusterPointEnd;
  std::vector<std::uint32_t> ClusterOf; // per position, its cluster
  std::vector<std::uint32_t> TetPos;    // per tet id, its position
  size_t ClustersMade = 0;              // clusters from the Morton order; new tets go after
  std::int64_t TopologyTets = 0;        // tets whose topology the last Validate derived
  // The queried points [PointOrderBegin, PointOrderEnd) in Morton order of
  // where they were when the topology was first seen, so that consecutive
  // queries of a changed object touch nearby buckets. Kept with the clusters.
  std::vector<std::uint32_t> PointOrder;
  std::int64_t PointOrderBegin = 0;
  std::int64_t PointOrderEnd = -1;
  std::uint64_t PointOrderCheck = 0;     // TopologyChecks when made
  std::vector<std::uint8_t> ClusterLive; // scratch: the cluster reaches the region
  std::vector<std::uint32_t> Considered; // scratch: the slots of live clusters

  // Per-tet data, indexed by slot: the tet id, or with clusters the tet's
  // position in cluster order (so that a live cluster's data is contiguous).
  // Hashed holds slots; Entry::Tet is always the tet id.
  std::vector<Box> TetBoxes;          // valid for the tets that were hashed
  std::vector<std::uint32_t> Outcode; // per point, for the region of interest
  std::vector<std::int16_t> TetLevel;
  std::vector<std::uint8_t> TetDegenerate;
  // Per tet id: 1 when its 6V (Volume6, the narrow phase's expression) is
  // positive; set for every tet that has entries.
  std::vector<std::uint8_t> TetPositive;
  std::vector<const double*> PartnerPoints; // scratch: partner vertices in VertexBounds
  // scratch: (partner object, end of its run in PartnerPoints), in order
  std::vector<std::pair<int, size_t>> PartnerRuns;
  std::vector<std::uint32_t> TetCells; // per tet, its number of cells (0: not hashed)
  std::vector<TetSpan> TetSpans;       // per tet with cells, where they are (pass 1 for pass 2)
  std::vector<std::uint32_t> EntryBucket;
  std::vector<Entry> EntryOf;         // per entry, in Hashed order: what it puts into its cell
  std::vector<std::uint32_t> Touched; // its first TouchedCount: the buckets filled, in order
  size_t TouchedCount = 0;
  std::vector<Bucket> Buckets;
  EntryArrays Entries;
  Occupancy Near;                         // the coarse cells some hashed tet's AABB covers
  std::vector<std::uint32_t> Hashed;      // the tets with entries
  std::vector<std::uint32_t> HashedStart; // their entry offsets (prefix sums)
  FastMod Mod;
  std::vector<LevelInfo> Levels;
  // The hierarchy's query of a vertex p at all levels from one fixed-point
  // coordinate F = floor(p 2^(8 - FixedBase)), FixedBase the finest level:
  // at level l = FixedBase + d, the cell is F >> (d + 8) and Quant is
  // (F >> d) & 255, as floor(floor(y) / 2^d) = floor(y / 2^d). Exact, so
  // equal to what the build computes from p 2^-l, when p 2^-l is neither
  // subnormal nor beyond 2^44 at any level: FixedTiny <= |p| < FixedMax, or
  // p = 0. FixedQuery: the levels allow it (normal powers of two, at most
  // 40 levels apart).
  bool FixedQuery = false;
  int FixedBase = 0;
  double FixedScale = 1.0;
  double FixedMax = 0.0;
  double FixedTiny = 0.0;
  Box Bounds;        // union of the hashed tets' AABBs
  Occupancy Reached; // the cells the table was restricted to, when RoiUsed

  // Vertex hashing (Settings::Hashed, VertexMode): the partner vertices
  // (PartnerPoints) of this step in the cells of each level, by rows of
  // cells along x: row (y, z) of level i is VLevels[i].RowBase + (y - C0[1])
  // + N[1] (z - C0[2]), its vertices VX..VA[RowStart[row], RowStart[row +
  // 1]), ascending in x. A tet looks up the rows its AABB covers at its
  // level and, in each, the vertices whose x lies in its AABB.
  struct VertexLevel
  {
    int Level;
    Grid Cells;
    std::int64_t C0[3]; // the cell indices of the level's bounds' low corner
    std::int64_t N[3];  // cells per axis over the level's bounds
    std::uint64_t RowBase;
  };
  std::vector<VertexLevel> VLevels;   // one per level of Levels, in its order
  std::vector<std::int32_t> VLevelOf; // level - VLevelMin: index in VLevels
  int VLevelMin = 0;
  std::vector<std::uint32_t> RowStart;                // per row, + 1
  std::vector<double> VX, VY, VZ;                     // the vertices, row by row, ascending in x
  std::vector<const double*> VP;                      // their coordinates in their object
  std::vector<std::int32_t> VA;                       // their object
  std::vector<std::uint32_t> VRow;                    // scratch: per (vertex, level), its row
  std::vector<std::uint32_t> VSrc;                    // scratch: its index in PartnerPoints
  std::vector<std::pair<double, std::uint32_t>> VByX; // scratch: the vertices by x
  std::vector<std::pair<double, std::uint32_t>> VByXScratch;
  std::vector<std::uint16_t> VKey;
  Box VertexBounds; // bounds of all points
  std::int64_t Degenerate = 0;

  // The small fields together (no padding between the large ones).
  std::uint32_t Stamp = 0; // of this table's current build
  int BuiltMethod = -1;
  bool SortedValid = false;       // SortedX / SortedIds hold the queried range
  bool Valid = false;             // the table matches the identity above
  bool SortedBuckets = false;     // each bucket's entries ascend in Lo.x
  bool RoiUsed = false;           // hashed only where partners could reach
  bool VertexMode = false;        // the partner vertices are hashed, not the tets (VLevels)
  bool SlotsArePositions = false; // slots are positions in cluster order (ClusterTet)
  // Only the object's own vertices, all of them, query this table (dense
  // self-collision): each lies in a hashed AABB of its own tets, so Near
  // can skip no lookup.
  bool OwnVerticesOnly = false;
  bool NearSkipped = false; // Near is one marked cell (MarkNear)
};

double Orient(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& p)
{
  return glm::dot(glm::cross(b - a, c - a), p - a);
}

inline double Volume6(const double* a, const double* b, const double* c, const double* d)
{
  return Orient(glm::dvec3(a[0], a[1], a[2]), glm::dvec3(b[0], b[1], b[2]),
    glm::dvec3(c[0], c[1], c[2]), glm::dvec3(d[0], d[1], d[2]));
}

inline glm::dvec3 Pt(const double* pts, std::int64_t id)
{
  return glm::dvec3(pts[3 * id], pts[3 * id + 1], pts[3 * id + 2]);
}

// For vertex i of a tet, the other three in the tet's order.
constexpr int FaceOf[4][3] = { { 1, 2, 3 }, { 0, 2, 3 }, { 0, 1, 3 }, { 0, 1, 2 } };

/// Vertex-in-tet with the canonical face rule; fills barycentric weights.
/// Inline in both query loops (called from two, the compiler made it a
/// call: +2.6 % instructions on scene C). `positive`: whether the tet's
/// Volume6 is positive, as its build computed it (the same expression, so
/// the same sign; only non-degenerate tets are tested).
HSS_COLLISION_INLINE bool InsideTet(
  const double* pts, const std::int64_t* tet, const double* p, bool positive, double bary[4])
{
  const glm::dvec3 q(p[0], p[1], p[2]);
  const glm::dvec3 v[4] = { Pt(pts, tet[0]), Pt(pts, tet[1]), Pt(pts, tet[2]), Pt(pts, tet[3]) };
  double w[4];
  double sum = 0;
  for (int i = 0; i < 4; ++i)
  {
    // Sort the face's three ids ascending, tracking the permutation parity.
    int f[3] = { FaceOf[i][0], FaceOf[i][1], FaceOf[i][2] };
    bool odd = false;
    if (tet[f[0]] > tet[f[1]])
    {
      std::swap(f[0], f[1]);
      odd = !odd;
    }
    if (tet[f[1]] > tet[f[2]])
    {
      std::swap(f[1], f[2]);
      odd = !odd;
    }
    if (tet[f[0]] > tet[f[1]])
    {
      std::swap(f[0], f[1]);
      odd = !odd;
    }
    const glm::dvec3 n = glm::cross(v[f[1]] - v[f[0]], v[f[2]] - v[f[0]]);
    const double raw = glm::dot(n, q - v[f[0]]);
    double d = raw;
    if (d == 0.0)
    {
      // On the plane: decide as for the point moved by (e, e^2, e^3), e -> 0+.
      d = n.x != 0.0 ? n.x : (n.y != 0.0 ? n.y : n.z);
    }
    // Which side of the canonical face the tet lies on: orient(face in tet
    // order, opposite vertex) is -vol6, +vol6, -vol6, +vol6 for i = 0..3
    // (moving vertex i to the end is a permutation of parity 3 - i), and the
    // canonical reordering flips it when odd.
    const bool tetPositive = (positive == (i % 2 == 1)) != odd;
    const bool inside = (d > 0) == tetPositive;
    if (!inside)
    {
      return false;
    }
    w[i] = std::max(0.0, tetPositive ? raw : -raw);
    sum += w[i];
  }
  if (bary)
  {
    const double inv = sum > 0 ? 1.0 / sum : 0.25;
    for (int i = 0; i < 4; ++i)
    {
      bary[i] = sum > 0 ? w[i] * inv : 0.25;
    }
  }
  return true;
}

struct Candidate
{
  std::int32_t VertexObject;
  std::int32_t TetObject;
  std::int64_t VertexId;
  std::int64_t TetId;
};

/// A growing list of candidates whose Push is a store and a compare inline
/// (std::vector::push_back stayed a call in the lookup loop).
class CandidateList
{
public:
  void Clear() { this->Count = 0; }
  void Push(const Candidate& c)
  {
    if (this->Count == this->Store.size())
    {
      this->Grow();
    }
    this->Store[this->Count++] = c;
  }
  const Candidate* begin() const { return this->Store.data(); }
  const Candidate* end() const { return this->Store.data() + this->Count; }
  size_t Size() const { return this->Count; }

private:
  HSS_COLLISION_NOINLINE void Grow() { this->Store.resize(2 * this->Store.size() + 256); }
  std::vector<Candidate> Store;
  size_t Count = 0;
};

bool ContactLess(const Contact& a, const Contact& b)
{
  if (a.VertexObject != b.VertexObject)
  {
    return a.VertexObject < b.VertexObject;
  }
  if (a.VertexId != b.VertexId)
  {
    return a.VertexId < b.VertexId;
  }
  if (a.TetObject != b.TetObject)
  {
    return a.TetObject < b.TetObject;
  }
  return a.TetId < b.TetId;
}

/// Runs f(begin, end) over [0, n) in parallel or serially.
template<typename F>
void ForRange(bool threaded, std::int64_t n, std::int64_t grain, F&& f)
{
  if (n <= 0)
  {
    return;
  }
  if (threaded && n > grain)
  {
    vtkSMPTools::For(0, n, grain, f);
  }
  else
  {
    f(0, n);
  }
}
} // namespace

const char* MethodName(Method m)
{
  switch (m)
  {
    case Method::Hierarchical:
      return "hierarchical";
    case Method::Uniform:
      return "uniform";
    case Method::BruteForce:
      return "brute";
  }
  return "unknown";
}

bool ParseMethod(const std::string& s, Method& m)
{
  if (s == "hierarchical" || s == "Hierarchical")
  {
    m = Method::Hierarchical;
  }
  else if (s == "uniform" || s == "Uniform")
  {
    m = Method::Uniform;
  }
  else if (s == "brute" || s == "bruteforce" || s == "BruteForce" || s == "brute-force")
  {
    m = Method::BruteForce;
  }
  else
  {
    return false;
  }
  return true;
}

double TetVolume6(const double* a, const double* b, const double* c, const double* d)
{
  return Volume6(a, b, c, d);
}

namespace
{
/// |6V| <= 1e-12 s^3 with s the longest side of the tet's AABB.
inline bool Degenerate(double vol6, double s)
{
  return !(std::abs(vol6) > 1e-12 * s * s * s) || !std::isfinite(vol6);
}
} // namespace

bool IsDegenerateTet(const double* a, const double* b, const double* c, const double* d)
{
  return Degenerate(TetVolume6(a, b, c, d), LongestSide(TetBox(a, b, c, d)));
}

std::vector<std::uint8_t> SurfaceVertexMask(
  const std::int64_t* tets, std::int64_t numberOfTets, std::int64_t numberOfPoints)
{
  std::vector<std::uint8_t> mask(static_cast<size_t>(std::max<std::int64_t>(numberOfPoints, 0)), 0);
  std::vector<std::array<std::int64_t, 3>> faces;
  faces.reserve(static_cast<size_t>(numberOfTets) * 4);
  for (std::int64_t t = 0; t < numberOfTets; ++t)
  {
    for (const auto& f : FaceOf)
    {
      std::array<std::int64_t, 3> face = { tets[4 * t + f[0]], tets[4 * t + f[1]],
        tets[4 * t + f[2]] };
      std::sort(face.begin(), face.end());
      faces.push_back(face);
    }
  }
  std::sort(faces.begin(), faces.end());
  for (size_t i = 0; i < faces.size();)
  {
    size_t j = i + 1;
    while (j < faces.size() && faces[j] == faces[i])
    {
      ++j;
    }
    if (j - i == 1)
    {
      for (auto id : faces[i])
      {
        if (id >= 0 && id < numberOfPoints)
        {
          mask[static_cast<size_t>(id)] = 1;
        }
      }
    }
    i = j;
  }
  return mask;
}

class DetectorImpl
{
public:
  Settings Config;
  std::uint64_t FixedTableSize = 0; // Config.TableSize as a prime (0: chosen per table)
  std::unordered_map<std::uint64_t, bool> PairMask; // key a * 2^32 + b
  std::vector<ObjectTable> Tables;
  Statistics Stats;
  double FrozenUniformSize = 0;
  std::vector<std::int64_t> FrozenSizes;
  std::vector<Status> ObjectStatus; // scratch: per object, of this step
  std::vector<char> Rehashed;       // scratch: per object, hashed this step

  /// Runs f(o) for every object, in parallel (one object per task) or not.
  template<typename F>
  void ForObjects(bool parallel, size_t n, F&& f)
  {
    if (parallel)
    {
      // Nested: a thread done with its objects helps with another's passes.
      vtkSMPTools::LocalScope(vtkSMPTools::Config(true),
        [&]()
        {
          vtkSMPTools::For(0, static_cast<std::int64_t>(n), 1,
            [&](std::int64_t b, std::int64_t e)
            {
              for (std::int64_t o = b; o < e; ++o)
              {
                f(static_cast<size_t>(o));
              }
            });
        });
      return;
    }
    for (size_t o = 0; o < n; ++o)
    {
      f(o);
    }
  }
  std::vector<std::vector<size_t>> Reaching; // scratch: per object, who can reach it
  std::vector<double> PhaseMs;               // scratch: per object, hashing ms
  /// What one thread (or the serial path) found: the candidates of its
  /// current chunk of vertices, the contacts among them, counts and times.
  struct Worker
  {
    CandidateList Candidates;
    std::vector<Contact> Contacts;
    std::int64_t Found = 0; // candidates, all chunks
    double LookupMs = 0;
    double NarrowMs = 0;
    void Reset()
    {
      this->Contacts.clear();
      this->Found = 0;
      this->LookupMs = 0;
      this->NarrowMs = 0;
    }
  };
  Worker Serial;
  /// Per-thread workers, kept between steps: making a vtkSMPThreadLocal
  /// reads the system's CPU count from a file.
  vtkSMPThreadLocal<Worker> Workers;

  static std::uint64_t Key(int a, int b)
  {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
      static_cast<std::uint32_t>(b);
  }

  bool PairOn(int a, int b) const
  {
    auto it = this->PairMask.find(Key(std::min(a, b), std::max(a, b)));
    if (it != this->PairMask.end())
    {
      return it->second;
    }
    return a != b || this->Config.SelfCollision;
  }

  /// Checks an object and computes the bounds of its points in the same pass.
  static Status Validate(const Object& obj, size_t o, ObjectTable& table);
  static void EnsureSorted(const Object& a, ObjectTable& ta);
  static bool EnsureClusters(const Object& obj, ObjectTable& tab);
  static bool PatchTopology(const Object& obj, ObjectTable& tab, std::string& error);
  static void PatchClusters(const Object& obj, ObjectTable& tab, std::int64_t oldTets);
  static bool EnsurePointOrder(
    const Object& obj, ObjectTable& tab, std::int64_t begin, std::int64_t end);
  template<typename F>
  static void ForVerticesIn(
    const Object& a, ObjectTable& ta, bool indexIt, const Box& region, F&& fn);
  double AverageEdge(const std::vector<Object>& objects) const;
  /// Hashes an object: only the tets the region `roi` (and the marked
  /// cells of `occupied`) can reach, or all of them without a region. A
  /// table hashed in full for many steps has its buckets sorted
  /// (`sortBuckets`); one remade every step does not.
  Status Build(const Object& obj, ObjectTable& table, double uniformSize, const Box* roi,
    const Occupancy* occupied, bool sortBuckets);
  // Build's passes, in order.
  /// The tets Build looks at: `Considered[0, Count)` (slots), or all tets
  /// with null; with `Outcode`, each point's region outcode (and cells).
  struct Selection
  {
    const std::uint32_t* Considered;
    const std::uint32_t* Outcode;
    std::int64_t Count;
  };
  /// No vertex can reach the object: no entries, no bounds, no levels.
  static void ClearTable(ObjectTable& tab);
  /// Pass 0: the clusters, or the points' outcodes, against the region.
  Selection SelectTets(const Object& obj, ObjectTable& tab, const Box* roi,
    const Occupancy* occupied, bool clustered) const;
  /// Pass 1: AABB, degeneracy, level and cell count of the selected tets;
  /// an error names the smallest tet whose cells cannot be counted.
  Status MeasureTets(const Object& obj, ObjectTable& tab, const Selection& sel, const Box* roi,
    const Occupancy* occupied, bool clustered, const Grid& ugrid) const;
  /// The hashed tets and their entry offsets; returns the entry count.
  std::uint64_t ListHashed(ObjectTable& tab, const Selection& sel) const;
  /// The hashed tets' bounds, the levels and their bounds, the fixed-point query.
  void FindLevels(ObjectTable& tab, double uniformSize) const;
  /// The near grid: the cells some hashed tet's AABB covers, or (unless
  /// `full`) one marked cell where it would cost more than it saves.
  static void MarkNear(ObjectTable& tab, bool full);
  /// The table's size (a prime) and its time stamp.
  void SizeTable(ObjectTable& tab, std::uint64_t total) const;
  /// Pass 2: every entry's bucket and quantised box.
  void WriteEntries(ObjectTable& tab, const Grid& ugrid, bool clustered, std::uint64_t total) const;
  /// Pass 3: the counting sort into buckets (MergeBuckets for a sorted table).
  static void FillBuckets(ObjectTable& tab, std::uint64_t total);
  /// Whether to hash the partner vertices instead of the tets (Settings::Hashed).
  bool WantVertexHashing(const ObjectTable& tab) const;
  /// Vertex hashing: the partner vertices into the rows of cells of each
  /// level; false (nothing changed) when a level has too many rows.
  static bool HashVertices(ObjectTable& tab);
  /// Vertex hashing's lookups and tests: each hashed tet of object b
  /// against the vertices in the rows its AABB covers at its level.
  void QueryVertices(const std::vector<Object>& objects, int b);
  /// A sorted table's buckets: a tet's entries merged, sorted by Lo.x.
  static void MergeBuckets(ObjectTable& tab, std::uint64_t total);
  /// Looks vertex v of object a, at p, up in object b's table; appends the
  /// (vertex, tet) pairs whose boxes may hold it to `out`.
  void Probe(const std::vector<Object>& objects, int a, std::int64_t v, const double* p, int b,
    CandidateList& out) const;
  /// Looks up, in object b's table, the partner vertices gathered for it,
  /// chunk by chunk, and tests each chunk's candidates at once (narrow
  /// phase) while its tets are fresh; with threads, into the thread-local
  /// workers.
  void QueryTable(const std::vector<Object>& objects, int b);
};

/// The ids [begin, end) of an object's queried vertices (Object::QueryBegin
/// and QueryEnd clamped to its points).
namespace
{
void QueriedRange(const Object& a, std::int64_t& begin, std::int64_t& end)
{
  end = a.QueryEnd < 0 ? a.NumberOfPoints : std::min(a.QueryEnd, a.NumberOfPoints);
  begin = std::clamp<std::int64_t>(a.QueryBegin, 0, end);
}
} // namespace

/// Calls fn(p) for each queried vertex p of object `a` that lies in
/// `region`. With `indexIt` (the object did not change), a sorted-by-x index
/// is built once and then searched instead of scanning every vertex.
template<typename F>
void DetectorImpl::ForVerticesIn(
  const Object& a, ObjectTable& ta, bool indexIt, const Box& region, F&& fn)
{
  std::int64_t begin = 0;
  std::int64_t end = 0;
  QueriedRange(a, begin, end);
  if (region.Lo[0] > region.Hi[0] || end <= begin)
  {
    return;
  }
  const auto visit = [&](std::int64_t v)
  {
    const double* p = a.Points + 3 * v;
    if (Contains(region, p))
    {
      fn(p);
    }
  };
  if (indexIt)
  {
    EnsureSorted(a, ta);
  }
  if (indexIt && ta.SortedValid && ta.SortedBegin == begin && ta.SortedEnd == end)
  {
    auto it = std::lower_bound(ta.SortedX.begin(), ta.SortedX.end(), region.Lo[0]);
    for (size_t i = static_cast<size_t>(it - ta.SortedX.begin());
         i < ta.SortedX.size() && ta.SortedX[i] <= region.Hi[0]; ++i)
    {
      const std::uint32_t v = ta.SortedIds[i];
      if (!a.QueryMask || a.QueryMask[v])
      {
        visit(v);
      }
    }
    return;
  }
  if (ta.CheckedTopology != 0 && ta.PointOrderCheck == ta.TopologyChecks &&
    ta.PointOrderBegin == begin && ta.PointOrderEnd == end)
  {
    // In Morton order (see EnsurePointOrder): consecutive lookups of the
    // gathered points touch nearby buckets.
    for (const std::uint32_t v : ta.PointOrder)
    {
      if (!a.QueryMask || a.QueryMask[v])
      {
        visit(v);
      }
    }
    return;
  }
  for (std::int64_t v = begin; v < end; ++v)
  {
    if (!a.QueryMask || a.QueryMask[v])
    {
      visit(v);
    }
  }
}

/// Builds the sorted-by-x index of an unchanged object's queried range
/// unless it is there already.
void DetectorImpl::EnsureSorted(const Object& a, ObjectTable& ta)
{
  std::int64_t begin = 0;
  std::int64_t end = 0;
  QueriedRange(a, begin, end);
  if (!ta.SortedValid || ta.SortedBegin != begin || ta.SortedEnd != end)
  {
    // All vertices of the range; the query mask is applied when it is used
    // (its contents may change while the object does not).
    ta.SortedIds.clear();
    for (std::int64_t v = begin; v < end; ++v)
    {
      ta.SortedIds.push_back(static_cast<std::uint32_t>(v));
    }
    std::sort(ta.SortedIds.begin(), ta.SortedIds.end(),
      [&a](std::uint32_t x, std::uint32_t y)
      {
        return a.Points[3 * static_cast<std::int64_t>(x)] <
          a.Points[3 * static_cast<std::int64_t>(y)];
      });
    ta.SortedX.resize(ta.SortedIds.size());
    for (size_t i = 0; i < ta.SortedIds.size(); ++i)
    {
      ta.SortedX[i] = a.Points[3 * static_cast<std::int64_t>(ta.SortedIds[i])];
    }
    ta.SortedValid = true;
    ta.SortedBegin = begin;
    ta.SortedEnd = end;
  }
}

Status DetectorImpl::Validate(const Object& obj, size_t o, ObjectTable& table)
{
  Box& bounds = table.VertexBounds;
  {
    const std::string name = "object " + std::to_string(o);
    if (obj.NumberOfPoints < 0 || obj.NumberOfTets < 0)
    {
      return { false, name + ": negative point or tet count" };
    }
    if ((obj.NumberOfPoints > 0 && !obj.Points) || (obj.NumberOfTets > 0 && !obj.Tets))
    {
      return { false, name + ": missing point or tet array" };
    }
    if (obj.NumberOfTets > std::numeric_limits<std::int32_t>::max())
    {
      return { false, name + ": more than 2^31 tets" };
    }
    // One pass without an exit (x - x is 0 exactly when x is finite); the
    // offending point is looked for only on failure.
    EmptyBox(bounds);
    double lo[3] = { bounds.Lo[0], bounds.Lo[1], bounds.Lo[2] };
    double hi[3] = { bounds.Hi[0], bounds.Hi[1], bounds.Hi[2] };
    bool finite = true;
    const double* const p = obj.Points;
    for (std::int64_t v = 0; v < obj.NumberOfPoints; ++v)
    {
      for (int k = 0; k < 3; ++k)
      {
        const double x = p[3 * v + k];
        finite &= (x - x == 0.0);
        lo[k] = std::min(lo[k], x);
        hi[k] = std::max(hi[k], x);
      }
    }
    if (!finite)
    {
      for (std::int64_t v = 0; v < obj.NumberOfPoints; ++v)
      {
        if (!std::isfinite(p[3 * v]) || !std::isfinite(p[3 * v + 1]) ||
          !std::isfinite(p[3 * v + 2]))
        {
          return { false,
            name + ": point " + std::to_string(v) + " has a NaN or infinite coordinate" };
        }
      }
    }
    for (int k = 0; k < 3; ++k)
    {
      bounds.Lo[k] = lo[k];
      bounds.Hi[k] = hi[k];
    }
    const bool topologyKnown = obj.TopologyVersion != 0 &&
      table.CheckedTopology == obj.TopologyVersion && table.CheckedTets == obj.Tets &&
      table.CheckedNumberOfTets == obj.NumberOfTets &&
      table.CheckedNumberOfPoints == obj.NumberOfPoints;
    table.TopologyTets = 0;
    bool patched = false;
    if (!topologyKnown && obj.TopologyVersion != 0 && obj.ChangedSince != 0 &&
      obj.ChangedSince != obj.TopologyVersion && table.CheckedTopology == obj.ChangedSince &&
      obj.NumberOfPoints >= table.CheckedNumberOfPoints)
    {
      std::string why;
      if (!PatchTopology(obj, table, why))
      {
        if (!why.empty())
        {
          return { false, name + ": " + why };
        }
      }
      else
      {
        patched = true;
      }
    }
    if (!topologyKnown && !patched)
    {
      table.TopologyTets = obj.NumberOfTets;
      table.CheckedTopology = 0;
      // One branch-free pass; the offending tet is looked for only on failure.
      const auto n = static_cast<std::uint64_t>(obj.NumberOfPoints);
      std::uint64_t bad = 0;
      for (std::int64_t i = 0; i < 4 * obj.NumberOfTets; ++i)
      {
        bad |= static_cast<std::uint64_t>(static_cast<std::uint64_t>(obj.Tets[i]) >= n);
      }
      for (std::int64_t i = 0; bad && i < 4 * obj.NumberOfTets; ++i)
      {
        if (obj.Tets[i] < 0 || obj.Tets[i] >= obj.NumberOfPoints)
        {
          return { false,
            name + ": tet " + std::to_string(i / 4) + " refers to point " +
              std::to_string(obj.Tets[i]) + ", outside 0.." +
              std::to_string(obj.NumberOfPoints - 1) };
        }
      }
      table.CheckedTopology = obj.TopologyVersion;
      ++table.TopologyChecks;
      table.CheckedTets = obj.Tets;
      table.CheckedNumberOfTets = obj.NumberOfTets;
      table.CheckedNumberOfPoints = obj.NumberOfPoints;
      if (obj.TopologyVersion != 0)
      {
        // What the topology gives is made when it is first seen, not at the
        // first contact (which may be a cut step).
        std::int64_t begin = 0;
        std::int64_t end = 0;
        QueriedRange(obj, begin, end);
        EnsureClusters(obj, table);
        EnsurePointOrder(obj, table, begin, end);
      }
    }
  }
  return {};
}

/// Spreads the low 10 bits of x to every third bit (Morton interleaving).
std::uint32_t Spread3(std::uint32_t x)
{
  x &= 0x3ffU;
  x = (x | (x << 16)) & 0x030000ffU;
  x = (x | (x << 8)) & 0x0300f00fU;
  x = (x | (x << 4)) & 0x030c30c3U;
  x = (x | (x << 2)) & 0x09249249U;
  return x;
}

/// 30-bit Morton codes of points over a box (10 bits per axis, clamped).
struct MortonGrid
{
  Box Bounds;
  double Scale[3];
  explicit MortonGrid(const Box& b)
    : Bounds(b)
  {
    for (int k = 0; k < 3; ++k)
    {
      const double e = b.Hi[k] - b.Lo[k];
      this->Scale[k] = e > 0 ? 1023.0 / e : 0.0;
    }
  }
  std::uint32_t Code(const double p[3]) const
  {
    std::uint32_t code = 0;
    for (int k = 0; k < 3; ++k)
    {
      const double x = std::clamp((p[k] - this->Bounds.Lo[k]) * this->Scale[k], 0.0, 1023.0);
      code |= Spread3(static_cast<std::uint32_t>(x)) << k;
    }
    return code;
  }
};

/// Makes the tet clusters of an object whose topology is known (checked by
/// Validate under a non-zero TopologyVersion) unless they are there; false
/// when the topology is unknown, so that none can be kept.
bool DetectorImpl::EnsureClusters(const Object& obj, ObjectTable& tab)
{
  if (tab.CheckedTopology == 0)
  {
    return false;
  }
  if (tab.ClusterCheck == tab.TopologyChecks)
  {
    return true;
  }
  constexpr std::int64_t clusterSize = 32;
  const MortonGrid morton(tab.VertexBounds);
  std::vector<std::uint64_t> keys(static_cast<size_t>(obj.NumberOfTets));
  for (std::int64_t t = 0; t < obj.NumberOfTets; ++t)
  {
    double c[3] = { 0, 0, 0 };
    for (int i = 0; i < 4; ++i)
    {
      for (int k = 0; k < 3; ++k)
      {
        c[k] += 0.25 * obj.Points[3 * obj.Tets[4 * t + i] + k];
      }
    }
    keys[static_cast<size_t>(t)] =
      (static_cast<std::uint64_t>(morton.Code(c)) << 32) | static_cast<std::uint32_t>(t);
  }
  std::sort(keys.begin(), keys.end());
  tab.ClusterTet.resize(keys.size());
  tab.ClusterConn.resize(4 * keys.size());
  tab.ClusterTetStart.clear();
  tab.ClusterPoint.clear();
  tab.ClusterPointStart.assign(1, 0);
  std::vector<std::uint32_t> ids;
  for (size_t i = 0; i < keys.size(); ++i)
  {
    tab.ClusterTet[i] = static_cast<std::uint32_t>(keys[i]);
    if (i % clusterSize == 0)
    {
      tab.ClusterTetStart.push_back(static_cast<std::uint32_t>(i));
    }
    const std::int64_t* tet = obj.Tets + 4 * static_cast<std::int64_t>(tab.ClusterTet[i]);
    for (int k = 0; k < 4; ++k)
    {
      tab.ClusterConn[4 * i + static_cast<size_t>(k)] = static_cast<std::uint32_t>(tet[k]);
      ids.push_back(static_cast<std::uint32_t>(tet[k]));
    }
    if ((i + 1) % clusterSize == 0 || i + 1 == keys.size())
    {
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      tab.ClusterPoint.insert(tab.ClusterPoint.end(), ids.begin(), ids.end());
      tab.ClusterPointStart.push_back(static_cast<std::uint32_t>(tab.ClusterPoint.size()));
      ids.clear();
    }
  }
  tab.ClusterTetStart.push_back(static_cast<std::uint32_t>(keys.size()));
  tab.ClusterTetEnd.assign(tab.ClusterTetStart.begin() + 1, tab.ClusterTetStart.end());
  tab.ClusterTetStart.pop_back();
  tab.ClusterPointEnd.assign(tab.ClusterPointStart.begin() + 1, tab.ClusterPointStart.end());
  tab.ClusterPointStart.pop_back();
  tab.ClusterOf.resize(keys.size());
  tab.TetPos.resize(keys.size());
  for (size_t c = 0; c < tab.ClusterTetStart.size(); ++c)
  {
    for (std::uint32_t i = tab.ClusterTetStart[c]; i < tab.ClusterTetEnd[c]; ++i)
    {
      tab.ClusterOf[i] = static_cast<std::uint32_t>(c);
      tab.TetPos[tab.ClusterTet[i]] = i;
    }
  }
  tab.ClustersMade = tab.ClusterTetStart.size();
  tab.ClusterCheck = tab.TopologyChecks;
  // Room for topology edits (PatchClusters), so that the first ones move no
  // large array (a fresh megabyte costs milliseconds on a virtual machine).
  const size_t more = keys.size() + keys.size() / 2 + 64;
  tab.ClusterTet.reserve(more);
  tab.ClusterConn.reserve(4 * more);
  tab.ClusterOf.reserve(more);
  tab.TetPos.reserve(more);
  tab.ClusterPoint.reserve(tab.ClusterPoint.size() + tab.ClusterPoint.size() / 2 + 64);
  tab.TetBoxes.reserve(more);
  tab.TetLevel.reserve(more);
  tab.TetDegenerate.reserve(more);
  tab.TetCells.reserve(more);
  tab.TetSpans.reserve(more);
  tab.PointOrder.reserve(static_cast<size_t>(obj.NumberOfPoints + obj.NumberOfPoints / 2 + 64));
  return true;
}

/// A topology edit (Object::ChangedSince names the version this table last
/// checked): checks the changed tets' point ids and patches what was
/// derived from the old topology, in time proportional to the edit. False
/// with an empty error when the edit does not list every new slot (then the
/// topology is checked as new), false with an error for bad ids.
bool DetectorImpl::PatchTopology(const Object& obj, ObjectTable& tab, std::string& error)
{
  const std::int64_t nt = obj.NumberOfTets;
  const std::int64_t oldTets = tab.CheckedNumberOfTets;
  const std::int64_t oldPoints = tab.CheckedNumberOfPoints;
  if (obj.NumberOfChangedTets < 0 || (obj.NumberOfChangedTets > 0 && !obj.ChangedTets))
  {
    error = "ChangedTets is missing or its count is negative";
    return false;
  }
  std::int64_t listedNew = 0;
  std::vector<std::uint8_t> seen(static_cast<size_t>(std::max<std::int64_t>(nt - oldTets, 0)), 0);
  for (std::int64_t i = 0; i < obj.NumberOfChangedTets; ++i)
  {
    const std::int64_t t = obj.ChangedTets[i];
    if (t < 0)
    {
      error = "changed tet slot " + std::to_string(t) + " is negative";
      return false;
    }
    if (t >= nt)
    {
      continue; // gone
    }
    for (int k = 0; k < 4; ++k)
    {
      const std::int64_t id = obj.Tets[4 * t + k];
      if (id < 0 || id >= obj.NumberOfPoints)
      {
        error = "tet " + std::to_string(t) + " refers to point " + std::to_string(id) +
          ", outside 0.." + std::to_string(obj.NumberOfPoints - 1);
        return false;
      }
    }
    if (t >= oldTets && !seen[static_cast<size_t>(t - oldTets)])
    {
      seen[static_cast<size_t>(t - oldTets)] = 1;
      ++listedNew;
    }
  }
  if (listedNew != std::max<std::int64_t>(nt - oldTets, 0))
  {
    return false; // a new slot is not listed: its ids were never checked
  }
  if (tab.ClusterCheck == tab.TopologyChecks)
  {
    PatchClusters(obj, tab, oldTets);
  }
  if (tab.PointOrderCheck == tab.TopologyChecks && tab.PointOrderEnd == oldPoints)
  {
    // New points go to the end of the order (they lie where the edit was).
    for (std::int64_t v = oldPoints; v < obj.NumberOfPoints; ++v)
    {
      tab.PointOrder.push_back(static_cast<std::uint32_t>(v));
    }
    tab.PointOrderEnd = obj.NumberOfPoints;
  }
  tab.CheckedTopology = obj.TopologyVersion;
  tab.CheckedTets = obj.Tets;
  tab.CheckedNumberOfTets = nt;
  tab.CheckedNumberOfPoints = obj.NumberOfPoints;
  tab.TopologyTets = obj.NumberOfChangedTets + std::max<std::int64_t>(oldTets - nt, 0);
  return true;
}

/// Takes every changed or removed tet out of its cluster (the cluster's last
/// tet fills its place) and appends the changed ones that remain to the
/// open cluster at the end (a new one every 32 tets: an edit's tets lie
/// together); only the point lists of the clusters touched are remade.
void DetectorImpl::PatchClusters(const Object& obj, ObjectTable& tab, std::int64_t oldTets)
{
  constexpr std::uint32_t clusterSize = 32;
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  const std::int64_t nt = obj.NumberOfTets;
  std::vector<std::uint32_t> dirty;
  const auto drop = [&](std::int64_t t)
  {
    if (t >= static_cast<std::int64_t>(tab.TetPos.size()) || tab.TetPos[t] == none)
    {
      return;
    }
    const std::uint32_t pos = tab.TetPos[t];
    const std::uint32_t c = tab.ClusterOf[pos];
    const std::uint32_t last = --tab.ClusterTetEnd[c];
    if (pos != last)
    {
      tab.ClusterTet[pos] = tab.ClusterTet[last];
      std::copy_n(&tab.ClusterConn[4 * static_cast<size_t>(last)], 4,
        &tab.ClusterConn[4 * static_cast<size_t>(pos)]);
      tab.TetPos[tab.ClusterTet[pos]] = pos;
    }
    tab.TetPos[t] = none;
    dirty.push_back(c);
  };
  for (std::int64_t i = 0; i < obj.NumberOfChangedTets; ++i)
  {
    if (obj.ChangedTets[i] < oldTets)
    {
      drop(obj.ChangedTets[i]);
    }
  }
  for (std::int64_t t = nt; t < oldTets; ++t)
  {
    drop(t);
  }
  tab.TetPos.resize(static_cast<size_t>(nt), none);
  for (std::int64_t i = 0; i < obj.NumberOfChangedTets; ++i)
  {
    const std::int64_t t = obj.ChangedTets[i];
    if (t >= nt || tab.TetPos[t] != none)
    {
      continue; // gone, or listed twice
    }
    const auto pos = static_cast<std::uint32_t>(tab.ClusterTet.size());
    const bool open = tab.ClusterTetStart.size() > tab.ClustersMade &&
      tab.ClusterTetEnd.back() == pos && pos - tab.ClusterTetStart.back() < clusterSize;
    if (!open)
    {
      tab.ClusterTetStart.push_back(pos);
      tab.ClusterTetEnd.push_back(pos);
      tab.ClusterPointStart.push_back(static_cast<std::uint32_t>(tab.ClusterPoint.size()));
      tab.ClusterPointEnd.push_back(static_cast<std::uint32_t>(tab.ClusterPoint.size()));
    }
    const auto c = static_cast<std::uint32_t>(tab.ClusterTetStart.size() - 1);
    tab.ClusterTet.push_back(static_cast<std::uint32_t>(t));
    for (int k = 0; k < 4; ++k)
    {
      tab.ClusterConn.push_back(static_cast<std::uint32_t>(obj.Tets[4 * t + k]));
    }
    tab.ClusterOf.push_back(c);
    tab.TetPos[t] = pos;
    ++tab.ClusterTetEnd[c];
    dirty.push_back(c);
  }
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  std::vector<std::uint32_t> ids;
  for (const std::uint32_t c : dirty)
  {
    ids.assign(tab.ClusterConn.begin() + 4 * static_cast<std::ptrdiff_t>(tab.ClusterTetStart[c]),
      tab.ClusterConn.begin() + 4 * static_cast<std::ptrdiff_t>(tab.ClusterTetEnd[c]));
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    if (ids.size() > tab.ClusterPointEnd[c] - tab.ClusterPointStart[c])
    {
      // It grew: its list moves to the end (the old place is left unused).
      tab.ClusterPointStart[c] = static_cast<std::uint32_t>(tab.ClusterPoint.size());
      tab.ClusterPoint.resize(tab.ClusterPoint.size() + ids.size());
    }
    std::copy(ids.begin(), ids.end(), tab.ClusterPoint.begin() + tab.ClusterPointStart[c]);
    tab.ClusterPointEnd[c] = tab.ClusterPointStart[c] + static_cast<std::uint32_t>(ids.size());
  }
  // When the edits have left more unused places than used ones, the next
  // detection clusters the object afresh (amortised over the edits).
  if (tab.ClusterTet.size() > 2 * static_cast<size_t>(nt) + 1024 ||
    tab.ClusterPoint.size() > 8 * static_cast<size_t>(nt) + 4096)
  {
    tab.ClusterCheck = 0;
  }
}

/// Makes the Morton order of the queried points [begin, end) of an object
/// whose topology is known, unless it is there; false when the topology is
/// unknown.
bool DetectorImpl::EnsurePointOrder(
  const Object& obj, ObjectTable& tab, std::int64_t begin, std::int64_t end)
{
  if (tab.CheckedTopology == 0)
  {
    return false;
  }
  if (tab.PointOrderCheck == tab.TopologyChecks && tab.PointOrderBegin == begin &&
    tab.PointOrderEnd == end)
  {
    return true;
  }
  const MortonGrid morton(tab.VertexBounds);
  std::vector<std::uint64_t> keys(static_cast<size_t>(end - begin));
  for (std::int64_t v = begin; v < end; ++v)
  {
    keys[static_cast<size_t>(v - begin)] =
      (static_cast<std::uint64_t>(morton.Code(obj.Points + 3 * v)) << 32) |
      static_cast<std::uint32_t>(v);
  }
  std::sort(keys.begin(), keys.end());
  tab.PointOrder.resize(keys.size());
  for (size_t i = 0; i < keys.size(); ++i)
  {
    tab.PointOrder[i] = static_cast<std::uint32_t>(keys[i]);
  }
  tab.PointOrderBegin = begin;
  tab.PointOrderEnd = end;
  tab.PointOrderCheck = tab.TopologyChecks;
  return true;
}

double DetectorImpl::AverageEdge(const std::vector<Object>& objects) const
{
  double sum = 0;
  std::int64_t n = 0;
  for (const auto& obj : objects)
  {
    for (std::int64_t t = 0; t < obj.NumberOfTets; ++t)
    {
      const std::int64_t* tet = obj.Tets + 4 * t;
      for (int i = 0; i < 4; ++i)
      {
        for (int j = i + 1; j < 4; ++j)
        {
          sum += glm::distance(Pt(obj.Points, tet[i]), Pt(obj.Points, tet[j]));
          ++n;
        }
      }
    }
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

Status DetectorImpl::Build(const Object& obj, ObjectTable& tab, double uniformSize, const Box* roi,
  const Occupancy* occupied, bool sortBuckets)
{
  const std::int64_t nt = obj.NumberOfTets;
  const bool uniform = this->Config.Algorithm == Method::Uniform;
  const bool brute = this->Config.Algorithm == Method::BruteForce;
  const bool clustered = roi && !(roi->Lo[0] > roi->Hi[0]) && EnsureClusters(obj, tab);
  // Per slot: a tet, or with clusters a position in cluster order.
  const size_t nts = clustered ? tab.ClusterTet.size() : static_cast<size_t>(nt);
  tab.TetBoxes.resize(nts);
  tab.TetLevel.resize(nts);
  tab.TetDegenerate.resize(nts);
  tab.TetCells.resize(nts);
  tab.TetSpans.resize(nts);
  tab.TetPositive.resize(static_cast<size_t>(nt));
  if (roi && roi->Lo[0] > roi->Hi[0])
  {
    // No vertex can reach this object: nothing to hash.
    ClearTable(tab);
    return {};
  }
  const Grid ugrid = LevelGrid(UniformLevel, uniform ? uniformSize : 1.0);
  const Selection sel = this->SelectTets(obj, tab, roi, occupied, clustered);
  if (Status st = this->MeasureTets(obj, tab, sel, roi, occupied, clustered, ugrid); !st.Ok)
  {
    return st;
  }
  const std::uint64_t total = this->ListHashed(tab, sel);
  if (total > std::numeric_limits<std::uint32_t>::max() / 2)
  {
    return { false, "more than 2^31 hash entries: choose a larger cell size" };
  }
  this->FindLevels(tab, uniformSize);
  tab.VertexMode = false;
  tab.SlotsArePositions = clustered;
  if (brute)
  {
    tab.Entries.Resize(0);
    return {};
  }
  if (!sortBuckets && this->WantVertexHashing(tab) && HashVertices(tab))
  {
    tab.VertexMode = true;
    tab.Entries.Resize(0);
    return {};
  }
  MarkNear(tab, sortBuckets);
  this->SizeTable(tab, total);
  this->WriteEntries(tab, ugrid, clustered, total);
  tab.SortedBuckets = sortBuckets;
  FillBuckets(tab, total);
  return {};
}

void DetectorImpl::ClearTable(ObjectTable& tab)
{
  tab.VertexMode = false;
  std::fill(tab.TetCells.begin(), tab.TetCells.end(), 0);
  tab.Entries.Resize(0);
  EmptyBox(tab.Bounds);
  tab.Near.Reset(tab.Bounds, 0); // an empty region covers nothing
  tab.NearSkipped = false;
  tab.Hashed.clear();
  tab.HashedStart.assign(1, 0);
  tab.Levels.clear();
  tab.Degenerate = 0;
}

DetectorImpl::Selection DetectorImpl::SelectTets(const Object& obj, ObjectTable& tab,
  const Box* roi, const Occupancy* occupied, bool clustered) const
{
  const std::int64_t nt = obj.NumberOfTets;
  // Pass 0 (parallel), with a region of interest: a 6-bit outcode per point
  // (below / above the region on each axis). A tet's AABB misses the region
  // exactly when its four points share a bit, so those tets are rejected
  // with four byte loads, before their AABB is computed.
  // With an occupancy grid, the point's packed cells follow in bits 8-25.
  // With clusters (a known topology), whole clusters that miss the region
  // are skipped first and the tets of the others tested by their AABB; the
  // outcodes serve an object whose topology is not known to stay.
  const std::uint32_t* outcode = nullptr;
  const std::uint32_t* considered = nullptr;
  std::int64_t nc = nt; // the tets to look at: considered[0, nc) or all
  if (clustered)
  {
    const auto clusters = static_cast<std::int64_t>(tab.ClusterTetStart.size());
    tab.ClusterLive.resize(static_cast<size_t>(clusters));
    const Box r = *roi;
    ForRange(this->Config.Threaded, clusters, 128,
      [&](std::int64_t b, std::int64_t e)
      {
        for (std::int64_t c = b; c < e; ++c)
        {
          Box cb;
          EmptyBox(cb);
          const auto cs = static_cast<size_t>(c);
          for (std::uint32_t i = tab.ClusterPointStart[cs]; i < tab.ClusterPointEnd[cs]; ++i)
          {
            GrowPoint(cb, obj.Points + 3 * static_cast<std::int64_t>(tab.ClusterPoint[i]));
          }
          tab.ClusterLive[cs] = Overlap(cb, r) && (!occupied || occupied->AnyBox(cb)) ? 1 : 0;
        }
      });
    tab.Considered.clear();
    for (size_t c = 0; c < tab.ClusterLive.size(); ++c)
    {
      if (tab.ClusterLive[c])
      {
        for (std::uint32_t j = tab.ClusterTetStart[c]; j < tab.ClusterTetEnd[c]; ++j)
        {
          tab.Considered.push_back(j);
        }
      }
    }
    considered = tab.Considered.data();
    nc = static_cast<std::int64_t>(tab.Considered.size());
  }
  else if (roi)
  {
    tab.Outcode.resize(static_cast<size_t>(obj.NumberOfPoints));
    const Box r = *roi;
    ForRange(this->Config.Threaded, obj.NumberOfPoints, 4096,
      [&](std::int64_t b, std::int64_t e)
      {
        for (std::int64_t v = b; v < e; ++v)
        {
          const double* p = obj.Points + 3 * v;
          unsigned code = 0;
          for (int k = 0; k < 3; ++k)
          {
            code |= (static_cast<unsigned>(p[k] < r.Lo[k]) << (2 * k)) |
              (static_cast<unsigned>(p[k] > r.Hi[k]) << (2 * k + 1));
          }
          if (occupied && code == 0)
          {
            code |= occupied->Packed(p) << 8;
          }
          tab.Outcode[static_cast<size_t>(v)] = code;
        }
      });
    outcode = tab.Outcode.data();
  }
  return { considered, outcode, nc };
}

Status DetectorImpl::MeasureTets(const Object& obj, ObjectTable& tab, const Selection& sel,
  const Box* roi, const Occupancy* occupied, bool clustered, const Grid& ugrid) const
{
  const std::int64_t nt = obj.NumberOfTets;
  const bool uniform = this->Config.Algorithm == Method::Uniform;
  const bool brute = this->Config.Algorithm == Method::BruteForce;
  const std::uint32_t* const outcode = sel.Outcode;
  const std::uint32_t* const considered = sel.Considered;
  const std::int64_t nc = sel.Count;
  // Pass 1 (parallel): AABB, degeneracy, level and number of cells of every
  // tet the region can reach.
  // The smallest id of a tet whose cells cannot be counted (nt: none). An
  // atomic, not a thread-local: constructing one of those asks the system for
  // its CPU count, a file read on every step.
  std::atomic<std::int64_t> firstBad{ nt };
  // Compiled twice: with the region tests (outcodes or clusters) and
  // without (every tet reached: dense self-collision, no region).
  const auto measure = [&](auto regionTag, std::int64_t b, std::int64_t e)
  {
    constexpr bool region = decltype(regionTag)::value;
    for (std::int64_t j = b; j < e; ++j)
    {
      const auto ts = static_cast<size_t>(considered ? considered[j] : j); // the slot
      std::int64_t t = j;
      std::int64_t tet[4];
      if (region && clustered)
      {
        t = tab.ClusterTet[ts];
        for (int i = 0; i < 4; ++i)
        {
          tet[i] = tab.ClusterConn[4 * ts + static_cast<size_t>(i)];
        }
      }
      else
      {
        std::copy(obj.Tets + 4 * t, obj.Tets + 4 * t + 4, tet);
      }
      bool outside = false;
      if (region && outcode)
      {
        const std::uint32_t c[4] = { outcode[tet[0]], outcode[tet[1]], outcode[tet[2]],
          outcode[tet[3]] };
        outside = ((c[0] & c[1] & c[2] & c[3]) & 0xffU) != 0;
        if (!outside && occupied)
        {
          // A point outside the region counts as its nearest region cell
          // (what Cell() clamps to), keeping the range conservative.
          std::uint32_t cc[4];
          for (int i = 0; i < 4; ++i)
          {
            cc[i] = (c[i] & 0xffU) == 0 ? c[i] >> 8 : occupied->Packed(obj.Points + 3 * tet[i]);
          }
          outside = !occupied->Any(cc);
        }
      }
      if (outside)
      {
        // Outside the region other objects' vertices can reach: neither
        // hashed nor checked, it cannot contain any queried vertex. (Of a
        // tet that is not hashed, only these two flags are read.)
        tab.TetDegenerate[ts] = 0;
        tab.TetCells[ts] = 0;
        continue;
      }
      const double* pa = obj.Points + 3 * tet[0];
      const double* pb = obj.Points + 3 * tet[1];
      const double* pc = obj.Points + 3 * tet[2];
      const double* pd = obj.Points + 3 * tet[3];
      const Box& box = tab.TetBoxes[ts] = TetBox(pa, pb, pc, pd);
      tab.TetCells[ts] = 0;
      if (region && clustered && !(Overlap(box, *roi) && (!occupied || occupied->AnyBox(box))))
      {
        tab.TetDegenerate[ts] = 0; // as above, tested by its AABB
        continue;
      }
      const double side = LongestSide(box);
      const double vol6 = Volume6(pa, pb, pc, pd);
      const bool degenerate = Degenerate(vol6, side);
      tab.TetDegenerate[ts] = degenerate ? 1 : 0;
      tab.TetPositive[static_cast<size_t>(t)] = vol6 > 0 ? 1 : 0;
      std::uint32_t cells = 0;
      if (!degenerate && !brute)
      {
        const int level = uniform ? UniformLevel : LevelOf(side);
        tab.TetLevel[ts] = static_cast<std::int16_t>(level);
        const Grid g = uniform ? ugrid : LevelGrid(level, 0);
        cells = CountCells(box, g, tab.TetSpans[ts]);
        if (cells == 0)
        {
          std::int64_t seen = firstBad.load(std::memory_order_relaxed);
          while (t < seen && !firstBad.compare_exchange_weak(seen, t, std::memory_order_relaxed))
          {
          }
        }
      }
      tab.TetCells[ts] = cells;
    }
  };
  ForRange(this->Config.Threaded, nc, 1024,
    [&](std::int64_t b, std::int64_t e)
    {
      if (outcode || clustered)
      {
        measure(std::true_type{}, b, e);
      }
      else
      {
        measure(std::false_type{}, b, e);
      }
    });
  if (const std::int64_t t = firstBad.load(); t < nt)
  {
    // The smallest failing tet id, whatever the thread count: its message.
    const std::int64_t* tet = obj.Tets + 4 * t;
    const Box box = TetBox(obj.Points + 3 * tet[0], obj.Points + 3 * tet[1],
      obj.Points + 3 * tet[2], obj.Points + 3 * tet[3]);
    const Grid g = uniform ? ugrid : LevelGrid(LevelOf(LongestSide(box)), 0);
    std::string why;
    CellCount(box, g, &why);
    return { false, "tet " + std::to_string(t) + why };
  }
  return {};
}

std::uint64_t DetectorImpl::ListHashed(ObjectTable& tab, const Selection& sel) const
{
  const bool brute = this->Config.Algorithm == Method::BruteForce;
  const std::uint32_t* const considered = sel.Considered;
  const std::int64_t nc = sel.Count;
  // The tets that have entries (the rest lie outside the region of
  // interest or are degenerate), their entry offsets, the degenerate count.
  // Without branches: which considered tets are hashed follows no pattern.
  tab.Hashed.resize(static_cast<size_t>(nc));
  tab.HashedStart.resize(static_cast<size_t>(nc) + 1);
  tab.HashedStart[0] = 0;
  std::uint64_t total = 0;
  size_t hashedCount = 0;
  std::int64_t degenerateCount = 0;
  for (std::int64_t j = 0; j < nc; ++j)
  {
    const auto ts = static_cast<size_t>(considered ? considered[j] : j);
    const std::uint32_t degenerate = tab.TetDegenerate[ts];
    const std::uint32_t cells = tab.TetCells[ts];
    const bool keep = !degenerate && (cells != 0 || brute);
    degenerateCount += degenerate;
    tab.Hashed[hashedCount] = static_cast<std::uint32_t>(ts);
    total += keep ? cells : 0;
    hashedCount += keep ? 1 : 0;
    tab.HashedStart[hashedCount] =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(total, UINT32_MAX));
  }
  tab.Degenerate = degenerateCount;
  tab.Hashed.resize(hashedCount);
  tab.HashedStart.resize(hashedCount + 1);
  return total;
}

void DetectorImpl::FindLevels(ObjectTable& tab, double uniformSize) const
{
  const bool uniform = this->Config.Algorithm == Method::Uniform;
  const bool brute = this->Config.Algorithm == Method::BruteForce;
  // Bounds of the hashed tets, levels and their bounds.
  EmptyBox(tab.Bounds);
  tab.Levels.clear();
  int minLevel = std::numeric_limits<int>::max();
  int maxLevel = std::numeric_limits<int>::min();
  if (!brute) // brute force has no levels (TetLevel is not set)
  {
    for (std::uint32_t t : tab.Hashed)
    {
      minLevel = std::min<int>(minLevel, tab.TetLevel[t]);
      maxLevel = std::max<int>(maxLevel, tab.TetLevel[t]);
    }
  }
  // (No hashed tet leaves minLevel > maxLevel: no levels.)
  const std::int64_t levelRange = static_cast<std::int64_t>(maxLevel) - minLevel;
  const bool boxPerLevel = !brute && !tab.Hashed.empty() && levelRange < 64;
  if (!boxPerLevel)
  {
    for (std::uint32_t t : tab.Hashed)
    {
      Grow(tab.Bounds, tab.TetBoxes[t]);
    }
  }
  if (boxPerLevel)
  {
    // A box per level of the range, indexed by level: no search per tet.
    std::array<Box, 64> boxes;
    const size_t range = static_cast<size_t>(levelRange) + 1;
    std::for_each(boxes.begin(), boxes.begin() + static_cast<std::ptrdiff_t>(range), EmptyBox);
    for (std::uint32_t t : tab.Hashed)
    {
      Grow(boxes[static_cast<size_t>(tab.TetLevel[t] - minLevel)], tab.TetBoxes[t]);
    }
    for (size_t i = 0; i < range; ++i)
    {
      if (boxes[i].Lo[0] <= boxes[i].Hi[0])
      {
        Grow(tab.Bounds, boxes[i]); // the hashed tets' bounds: the levels' union
        const int level = minLevel + static_cast<int>(i);
        tab.Levels.push_back(LevelInfo{ level, boxes[i], LevelGrid(level, uniformSize) });
      }
    }
  }
  else if (!brute && !tab.Hashed.empty())
  {
    // Levels far apart (parts of very different scales): found by search,
    // the level just used kept at the back (meshes come in runs of a level).
    for (std::uint32_t t : tab.Hashed)
    {
      const Box& box = tab.TetBoxes[t];
      const int level = tab.TetLevel[t];
      if (tab.Levels.empty() || tab.Levels.back().Level != level)
      {
        auto it = std::find_if(tab.Levels.begin(), tab.Levels.end(),
          [level](const LevelInfo& li) { return li.Level == level; });
        if (it == tab.Levels.end())
        {
          tab.Levels.push_back(LevelInfo{ level, box, LevelGrid(level, uniformSize) });
          continue;
        }
        std::iter_swap(it, tab.Levels.end() - 1);
      }
      Grow(tab.Levels.back().Bounds, box);
    }
  }
  std::sort(tab.Levels.begin(), tab.Levels.end(),
    [](const LevelInfo& a, const LevelInfo& b) { return a.Level < b.Level; });
  tab.FixedQuery = false;
  if (!uniform && !tab.Levels.empty())
  {
    const int l0 = tab.Levels.front().Level;
    const int l1 = tab.Levels.back().Level;
    tab.FixedQuery = l0 >= -900 && l1 <= 900 && l1 - l0 <= 40;
    tab.FixedBase = l0;
    tab.FixedScale = Pow2(8 - l0);
    tab.FixedMax = Pow2(44 + l0);
    tab.FixedTiny = Pow2(l1 - 1000);
  }
}

void DetectorImpl::MarkNear(ObjectTable& tab, bool full)
{
  // Marking costs about one level lookup per hashed tet (MarkBox) and can
  // save at most one lookup per level for each partner vertex: a table
  // remade every step marks one cell (a vertex is then looked up in vain,
  // still exact) when the vertices times the levels are fewer than
  // NearWorth times the hashed tets. A kept table gets the full grid
  // (below, and when it is kept: Detect).
  const auto levels = static_cast<std::uint64_t>(std::max<size_t>(tab.Levels.size(), 1));
  tab.NearSkipped = !full &&
    (tab.OwnVerticesOnly || tab.PartnerPoints.size() * levels < NearWorth * tab.Hashed.size());
  if (tab.NearSkipped)
  {
    tab.Near.Reset(tab.Bounds, std::numeric_limits<double>::infinity());
    tab.Near.MarkAll();
    return;
  }
  // The cells of a grid over the hashed tets (NearCellShare) that some tet
  // AABB covers: a vertex in another cell looks nothing up.
  tab.Near.Reset(tab.Bounds,
    NearCellShare * TypicalTetSide(tab.Bounds, static_cast<std::int64_t>(tab.Hashed.size())));
  for (std::uint32_t t : tab.Hashed)
  {
    tab.Near.MarkBox(tab.TetBoxes[t]);
  }
}

void DetectorImpl::SizeTable(ObjectTable& tab, std::uint64_t total) const
{
  // Table size: a prime near the number of entries unless set. A
  // hierarchy's cell holds few entries, and its levels share the table, so
  // a smaller table makes a vertex's lookups at levels with nothing near it
  // land on buckets filled by other levels (scanned in vain). A table
  // whose size is within a factor of two of that is kept, so that a
  // deforming object's table is not reallocated every step.
  std::uint64_t tableSize = tab.Buckets.size();
  if (this->FixedTableSize)
  {
    tableSize = this->FixedTableSize;
  }
  else
  {
    const std::uint64_t want =
      std::min<std::uint64_t>(std::max<std::uint64_t>(total, 17), 1ULL << 31);
    if (tableSize < want / 2 || tableSize > 2 * want || tab.BuiltTableSize != tableSize)
    {
      tableSize = NextPrime(want);
    }
  }
  if (tab.Buckets.size() != tableSize)
  {
    tab.Buckets.assign(tableSize, Bucket());
    tab.Stamp = 0;
    tab.Mod.Set(tableSize);
  }
  if (++tab.Stamp == 0) // wrapped around: the only time the table is cleared
  {
    std::fill(tab.Buckets.begin(), tab.Buckets.end(), Bucket());
    tab.Stamp = 1;
  }
  tab.BuiltTableSize = tableSize;
}

void DetectorImpl::WriteEntries(
  ObjectTable& tab, const Grid& ugrid, bool clustered, std::uint64_t total) const
{
  const bool uniform = this->Config.Algorithm == Method::Uniform;
  // Pass 2 (parallel): the bucket and the quantised box of every (tet,
  // cell) entry.
  tab.EntryBucket.resize(total);
  tab.EntryOf.resize(total);
  const auto nh = static_cast<std::int64_t>(tab.Hashed.size());
  // Raw pointers and the modulus, captured by value below: the entries'
  // byte stores may alias anything in memory, so members (or references
  // through the closure) would be reloaded after each.
  Entry* const entryOf = tab.EntryOf.data();
  std::uint32_t* const entryBucket = tab.EntryBucket.data();
  const FastMod mod = tab.Mod;
  ForRange(this->Config.Threaded, nh, 512,
    [&, eo = entryOf, eb = entryBucket, md = mod](std::int64_t b, std::int64_t e)
    {
      for (std::int64_t h = b; h < e; ++h)
      {
        const std::uint32_t ts = tab.Hashed[static_cast<size_t>(h)];
        std::uint32_t out = tab.HashedStart[static_cast<size_t>(h)];
        const int level = tab.TetLevel[ts];
        const TetSpan& span = tab.TetSpans[ts];
        Entry en;
        en.Level = static_cast<std::int16_t>(level);
        en.Tet = clustered ? tab.ClusterTet[ts] : ts;
        if (span.Two != TetSpan::General)
        {
          // At most two cells per axis (every tet of the hierarchy, s <= k):
          // the entries are written by one of eight straight-line bodies
          // (EntrySink). Per axis and cell index, the entry's Lo and Hi
          // bytes of that axis at their places in the entry's first eight
          // bytes (Lo[3], Hi[3], Level): an entry is three ORs, stored as
          // one word. Of two cells on an axis, the box runs to the first's
          // end and from the second's start, so only two Quant per axis are
          // needed.
          std::uint64_t word[3][2];
          std::uint64_t part[3][2];
          unsigned shift[3];
          const std::uint64_t prime[3] = { P1, P2, P3 };
          for (int k = 0; k < 3; ++k)
          {
            shift[k] = (span.Two >> k) & 1U;
            const std::uint64_t first = span.QLo[k];
            const std::uint64_t last = span.QHi[k];
            const unsigned at = 8 * static_cast<unsigned>(k);
            word[k][0] = (first << at) | ((last | (255U * shift[k])) << (at + 24));
            word[k][1] = last << (at + 24);
            part[k][0] = static_cast<std::uint64_t>(span.Lo[k]) * prime[k];
            part[k][1] = part[k][0] + prime[k]; // (lo + 1) prime, mod 2^64
          }
          const std::uint64_t levelWord =
            static_cast<std::uint64_t>(static_cast<std::uint16_t>(level)) << 48;
          const std::uint64_t lpart = static_cast<std::uint64_t>(level) * P4;
          for (int i = 0; i < 2; ++i) // the level goes with the x parts
          {
            word[0][i] |= levelWord;
            part[0][i] ^= lpart;
          }
          EntrySink{ eo, eb, md, en.Tet }.Write(span.Two, word, part, out);
          continue;
        }
        // More than two cells on an axis (the uniform grid's large tets) or
        // coordinates beyond 2^52 cells: the cells and ends again.
        const Grid g = uniform ? ugrid : LevelGrid(level, 0);
        const Box& box = tab.TetBoxes[ts];
        std::int64_t lo[3];
        std::int64_t hi[3];
        double slo[3];
        double shi[3];
        std::uint8_t qlo[3]; // Quant of the box's ends in their own cells
        std::uint8_t qhi[3];
        for (int k = 0; k < 3; ++k)
        {
          slo[k] = g.Scaled(box.Lo[k]);
          shi[k] = g.Scaled(box.Hi[k]);
          lo[k] = CellAndQuant(slo[k], qlo[k]);
          hi[k] = CellAndQuant(shi[k], qhi[k]);
        }
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
        {
          en.Lo[2] = Quant(slo[2], z);
          en.Hi[2] = Quant(shi[2], z);
          for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
          {
            en.Lo[1] = Quant(slo[1], y);
            en.Hi[1] = Quant(shi[1], y);
            for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
            {
              en.Lo[0] = Quant(slo[0], x);
              en.Hi[0] = Quant(shi[0], x);
              eo[out] = en;
              eb[out++] = static_cast<std::uint32_t>(md(CellHash(x, y, z, level)));
            }
          }
        }
      }
    });
}

void DetectorImpl::FillBuckets(ObjectTable& tab, std::uint64_t total)
{
  // Pass 3 (serial): counting sort into buckets, time-stamped; entries are
  // filled tet by tet, so one tet's entries in a bucket are adjacent.
  const std::uint32_t stamp = tab.Stamp;
  // At most one touched bucket per entry: written through a pointer (a
  // push_back per new bucket was a call each, and the stores made the
  // vectors' members reload).
  if (tab.Touched.size() < total)
  {
    tab.Touched.resize(total); // never shrunk: no clearing per step
  }
  {
    Bucket* const buckets = tab.Buckets.data();
    const std::uint32_t* const entryBucket = tab.EntryBucket.data();
    std::uint32_t* const touched = tab.Touched.data();
    size_t nt = 0;
    for (std::uint64_t i = 0; i < total; ++i)
    {
      const std::uint32_t b = entryBucket[i];
      Bucket& bk = buckets[b];
      if (bk.Stamp != stamp)
      {
        bk.Stamp = stamp;
        bk.Count = 0;
        touched[nt++] = b;
      }
      ++bk.Count;
    }
    tab.TouchedCount = nt;
  }
  std::uint32_t running = 0;
  for (size_t ti = 0; ti < tab.TouchedCount; ++ti)
  {
    const std::uint32_t b = tab.Touched[ti];
    Bucket& bk = tab.Buckets[b];
    bk.Begin = running;
    running += bk.Count;
    bk.Count = 0; // refilled below
  }
  tab.Entries.Resize(total);
  // A table hashed in full (its object did not change, so it is kept for
  // many steps) has each bucket sorted by (Lo.x, tet): a query stops early,
  // and a tet's entries in a bucket stay adjacent (they share Lo.x).
  if (!tab.SortedBuckets)
  {
    const EntryArrays::Writer out = tab.Entries.Write();
    Bucket* const buckets = tab.Buckets.data();
    const Entry* const entryOf = tab.EntryOf.data();
    const std::uint32_t* const entryBucket = tab.EntryBucket.data();
    for (std::uint64_t i = 0; i < total; ++i)
    {
      Bucket& bk = buckets[entryBucket[i]];
      out.Set(bk.Begin + bk.Count++, entryOf[i]);
    }
    return;
  }
  MergeBuckets(tab, total);
}

void DetectorImpl::MergeBuckets(ObjectTable& tab, std::uint64_t total)
{
  // A table hashed in full (its object did not change, so it is kept for
  // many steps): in each bucket a tet's entries (from cells whose hashes
  // collide) are merged into one with the union of their boxes (it holds
  // whatever one of them holds), then the bucket is sorted by Lo.x.
  std::vector<Entry> ordered(total);
  for (std::uint64_t i = 0; i < total; ++i)
  {
    Bucket& bk = tab.Buckets[tab.EntryBucket[i]];
    ordered[bk.Begin + bk.Count++] = tab.EntryOf[i];
  }
  std::uint32_t kept = 0;
  for (size_t ti = 0; ti < tab.TouchedCount; ++ti)
  {
    const std::uint32_t b = tab.Touched[ti];
    Bucket& bk = tab.Buckets[b];
    const auto first = ordered.begin() + bk.Begin;
    const auto last = first + bk.Count;
    std::sort(first, last, [](const Entry& x, const Entry& y) { return x.Tet < y.Tet; });
    auto out = first;
    for (auto it = first; it != last; ++it)
    {
      if (out != first && (out - 1)->Tet == it->Tet)
      {
        for (int k = 0; k < 3; ++k)
        {
          (out - 1)->Lo[k] = std::min((out - 1)->Lo[k], it->Lo[k]);
          (out - 1)->Hi[k] = std::max((out - 1)->Hi[k], it->Hi[k]);
        }
        continue;
      }
      *out++ = *it;
    }
    std::sort(first, out,
      [](const Entry& x, const Entry& y)
      { return x.Lo[0] != y.Lo[0] ? x.Lo[0] < y.Lo[0] : x.Tet < y.Tet; });
    std::uint32_t width = 0;
    for (auto it = first; it != out; ++it)
    {
      width = std::max<std::uint32_t>(width, it->Hi[0] - it->Lo[0]);
    }
    // Compact: the buckets are visited in Begin order, so moving left is safe.
    std::copy(first, out, ordered.begin() + kept);
    bk.Begin = kept;
    bk.Count = static_cast<std::uint32_t>(out - first);
    bk.Width = width;
    kept += bk.Count;
  }
  tab.Entries.Resize(kept);
  const EntryArrays::Writer out = tab.Entries.Write();
  for (std::uint32_t i = 0; i < kept; ++i)
  {
    out.Set(i, ordered[i]);
  }
}

bool DetectorImpl::WantVertexHashing(const ObjectTable& tab) const
{
  // Only when asked: on the dense scenes it runs fewer instructions (cubes16
  // -17 %, liver_self -15 %) and has fewer D1 misses than the tets' table,
  // but mispredicts two to three times as many branches (the rows' binary
  // searches and scans) and its steps take longer (README, issue 20).
  return this->Config.Hashed == HashedSide::Vertices && !tab.Levels.empty();
}

bool DetectorImpl::HashVertices(ObjectTable& tab)
{
  const std::vector<const double*>& near = tab.PartnerPoints;
  const size_t nl = tab.Levels.size();
  // The rows of each level's cells over the level's bounds (every tet of the
  // level lies in them); too many rows for the vertices: the tets' table.
  const double rowLimit = std::max(4096.0, 16.0 * static_cast<double>(near.size()));
  double rows = 0;
  tab.VLevels.resize(nl);
  for (size_t i = 0; i < nl; ++i)
  {
    const LevelInfo& li = tab.Levels[i];
    ObjectTable::VertexLevel& vl = tab.VLevels[i];
    vl.Level = li.Level;
    vl.Cells = li.Cells;
    for (int k = 0; k < 3; ++k)
    {
      // Of a hashed tet's AABB, CellCount checked the cell indices.
      vl.C0[k] = li.Cells.Cell(li.Bounds.Lo[k]);
      vl.N[k] = li.Cells.Cell(li.Bounds.Hi[k]) - vl.C0[k] + 1;
    }
    vl.RowBase = static_cast<std::uint64_t>(rows);
    rows += static_cast<double>(vl.N[1]) * static_cast<double>(vl.N[2]);
    if (rows > rowLimit)
    {
      return false;
    }
  }
  const int minLevel = tab.Levels.front().Level;
  const std::int64_t range = static_cast<std::int64_t>(tab.Levels.back().Level) - minLevel;
  tab.VLevelMin = minLevel;
  tab.VLevelOf.clear();
  if (range < 4096)
  {
    tab.VLevelOf.assign(static_cast<size_t>(range) + 1, -1);
    for (size_t i = 0; i < nl; ++i)
    {
      tab.VLevelOf[static_cast<size_t>(tab.Levels[i].Level - minLevel)] = static_cast<int>(i);
    }
  }
  // The vertices in ascending x, then a stable counting sort of the
  // (vertex, level) entries by row: each row comes out ascending in x.
  // (Many vertices: a radix sort of x quantised to 16 bits, which is
  // monotone, then an insertion sort for the few vertices that share a
  // quantum; std::sort cost liver_self 2.5 M instructions a step.)
  std::vector<std::pair<double, std::uint32_t>>& byX = tab.VByX;
  std::vector<std::pair<double, std::uint32_t>>& tmp = tab.VByXScratch;
  std::vector<std::uint16_t>& key = tab.VKey;
  const size_t np = near.size();
  byX.resize(np);
  if (np < 512)
  {
    // Few vertices (a small object's partners): a histogram costs more.
    for (size_t j = 0; j < np; ++j)
    {
      byX[j] = { near[j][0], static_cast<std::uint32_t>(j) };
    }
    std::sort(byX.begin(), byX.end());
  }
  else
  {
    tmp.resize(np);
    key.resize(np);
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (const double* p : near)
    {
      lo = std::min(lo, p[0]);
      hi = std::max(hi, p[0]);
    }
    const double scale = hi > lo ? 65535.0 / (hi - lo) : 0.0;
    std::uint32_t count[2][257] = {};
    for (size_t j = 0; j < np; ++j)
    {
      const double q = std::min((near[j][0] - lo) * scale, 65535.0);
      key[j] = static_cast<std::uint16_t>(q > 0 ? q : 0.0);
      ++count[0][(key[j] & 255U) + 1];
      ++count[1][(key[j] >> 8) + 1];
    }
    for (int b = 0; b < 2; ++b)
    {
      for (int k = 0; k < 256; ++k)
      {
        count[b][k + 1] += count[b][k];
      }
    }
    for (size_t j = 0; j < np; ++j)
    {
      tmp[count[0][key[j] & 255U]++] = { near[j][0], static_cast<std::uint32_t>(j) };
    }
    for (size_t i = 0; i < np; ++i)
    {
      byX[count[1][key[tmp[i].second] >> 8]++] = tmp[i];
    }
    for (size_t i = 1; i < np; ++i)
    {
      const auto e = byX[i];
      size_t k = i;
      for (; k > 0 && e < byX[k - 1]; --k)
      {
        byX[k] = byX[k - 1];
      }
      byX[k] = e;
    }
  }
  const auto nrows = static_cast<size_t>(rows);
  tab.RowStart.assign(nrows + 1, 0);
  tab.VRow.clear();
  tab.VSrc.clear();
  for (const auto& xj : byX)
  {
    const double* p = near[xj.second];
    for (size_t i = 0; i < nl; ++i)
    {
      const ObjectTable::VertexLevel& vl = tab.VLevels[i];
      if (!Contains(tab.Levels[i].Bounds, p))
      {
        continue;
      }
      const std::int64_t y = vl.Cells.Cell(p[1]) - vl.C0[1];
      const std::int64_t z = vl.Cells.Cell(p[2]) - vl.C0[2];
      const auto row =
        static_cast<std::uint32_t>(vl.RowBase + static_cast<std::uint64_t>(y + vl.N[1] * z));
      tab.VRow.push_back(row);
      tab.VSrc.push_back(xj.second);
      ++tab.RowStart[row + 1];
    }
  }
  for (size_t r = 0; r < nrows; ++r)
  {
    tab.RowStart[r + 1] += tab.RowStart[r];
  }
  const size_t ne = tab.VRow.size();
  tab.VX.resize(ne);
  tab.VY.resize(ne);
  tab.VZ.resize(ne);
  tab.VP.resize(ne);
  tab.VA.resize(ne);
  // RowStart's starts, advanced as the rows fill (in VRow's place: each
  // entry's row is read before the entry is placed).
  std::vector<std::uint32_t> next(tab.RowStart.begin(), tab.RowStart.end() - 1);
  const auto& runs = tab.PartnerRuns;
  for (size_t i = 0; i < ne; ++i)
  {
    const std::uint32_t j = tab.VSrc[i];
    // The partner object of the gathered vertex j: the run that holds it.
    size_t run = 0;
    while (j >= runs[run].second)
    {
      ++run;
    }
    const std::uint32_t at = next[tab.VRow[i]]++;
    const double* p = near[j];
    tab.VX[at] = p[0];
    tab.VY[at] = p[1];
    tab.VZ[at] = p[2];
    tab.VP[at] = p;
    tab.VA[at] = runs[run].first;
  }
  return true;
}

void DetectorImpl::QueryVertices(const std::vector<Object>& objects, int b)
{
  const ObjectTable& tb = this->Tables[static_cast<size_t>(b)];
  const Object& ob = objects[static_cast<size_t>(b)];
  const auto nh = static_cast<std::int64_t>(tb.Hashed.size());
  const auto work = [&](std::int64_t h0, std::int64_t h1)
  {
    Worker& w = this->Config.Threaded ? this->Workers.Local() : this->Serial;
    const auto c0 = Clock::now();
    std::int64_t found = 0;
    for (std::int64_t h = h0; h < h1; ++h)
    {
      const std::uint32_t ts = tb.Hashed[static_cast<size_t>(h)];
      const Box& box = tb.TetBoxes[ts];
      const int level = tb.TetLevel[ts];
      size_t li = 0;
      if (!tb.VLevelOf.empty())
      {
        li = static_cast<size_t>(tb.VLevelOf[static_cast<size_t>(level - tb.VLevelMin)]);
      }
      else
      {
        li = static_cast<size_t>(
          std::lower_bound(tb.VLevels.begin(), tb.VLevels.end(), level,
            [](const ObjectTable::VertexLevel& x, int l) { return x.Level < l; }) -
          tb.VLevels.begin());
      }
      const ObjectTable::VertexLevel& vl = tb.VLevels[li];
      // The cells of the AABB's ends, monotone: a vertex in the box lies in
      // a row between them (clamped to the level's rows, which hold them).
      const std::int64_t y0 = std::max<std::int64_t>(vl.Cells.Cell(box.Lo[1]) - vl.C0[1], 0);
      const std::int64_t y1 =
        std::min<std::int64_t>(vl.Cells.Cell(box.Hi[1]) - vl.C0[1], vl.N[1] - 1);
      const std::int64_t z0 = std::max<std::int64_t>(vl.Cells.Cell(box.Lo[2]) - vl.C0[2], 0);
      const std::int64_t z1 =
        std::min<std::int64_t>(vl.Cells.Cell(box.Hi[2]) - vl.C0[2], vl.N[2] - 1);
      const std::int64_t t = tb.SlotsArePositions ? tb.ClusterTet[ts] : ts;
      const std::int64_t* tet = ob.Tets + 4 * t;
      const bool positive = tb.TetPositive[static_cast<size_t>(t)] != 0;
      for (std::int64_t z = z0; z <= z1; ++z)
      {
        for (std::int64_t y = y0; y <= y1; ++y)
        {
          const std::uint64_t row = vl.RowBase + static_cast<std::uint64_t>(y + vl.N[1] * z);
          const double* const xs = tb.VX.data();
          // The first vertex with x >= the AABB's: a binary search whose
          // steps select without branching (the trip count is the row's).
          const std::uint32_t e = tb.RowStart[row + 1];
          std::uint32_t i = tb.RowStart[row];
          for (std::uint32_t len = e - i; len > 1;)
          {
            const std::uint32_t half = len / 2;
            i = xs[i + half - 1] < box.Lo[0] ? i + half : i;
            len -= half;
          }
          i += static_cast<std::uint32_t>(i < e && xs[i] < box.Lo[0]);
          // The vertices in the AABB's x range, those in its y and z range
          // kept without branches (which of them are is unpredictable), 64
          // at a time.
          std::uint32_t in[64];
          unsigned n = 64;
          while (n == 64)
          {
            n = 0;
            for (; i < e && xs[i] <= box.Hi[0] && n < 64; ++i)
            {
              in[n] = i;
              n += static_cast<unsigned>(tb.VY[i] >= box.Lo[1]) &
                static_cast<unsigned>(tb.VY[i] <= box.Hi[1]) &
                static_cast<unsigned>(tb.VZ[i] >= box.Lo[2]) &
                static_cast<unsigned>(tb.VZ[i] <= box.Hi[2]);
            }
            for (unsigned k = 0; k < n; ++k)
            {
              const std::uint32_t at = in[k];
              const int a = tb.VA[at];
              const double* p = tb.VP[at];
              const std::int64_t v = (p - objects[static_cast<size_t>(a)].Points) / 3;
              if (a == b && (tet[0] == v || tet[1] == v || tet[2] == v || tet[3] == v))
              {
                continue;
              }
              ++found;
              Contact out;
              if (InsideTet(ob.Points, tet, p, positive, out.Barycentric))
              {
                out.VertexObject = a;
                out.VertexId = v;
                out.TetObject = b;
                out.TetId = t;
                w.Contacts.push_back(out);
              }
            }
          }
        }
      }
    }
    w.Found += found;
    w.LookupMs += MsSince(c0);
  };
  if (!this->Config.Threaded || nh <= 256)
  {
    work(0, nh);
  }
  else
  {
    vtkSMPTools::For(0, nh, 256, work);
  }
}

HSS_COLLISION_INLINE void DetectorImpl::Probe(const std::vector<Object>& objects, int a,
  std::int64_t v, const double* p, int b, CandidateList& out) const
{
  const ObjectTable& tb = this->Tables[static_cast<size_t>(b)];
  if (!Contains(tb.Bounds, p))
  {
    return;
  }
  const Object& ob = objects[static_cast<size_t>(b)];
  const auto accept = [&](std::uint32_t t)
  {
    if (a == b)
    {
      const std::int64_t* tet = ob.Tets + 4 * static_cast<std::int64_t>(t);
      if (tet[0] == v || tet[1] == v || tet[2] == v || tet[3] == v)
      {
        return;
      }
    }
    out.Push(Candidate{ a, b, v, static_cast<std::int64_t>(t) });
  };
  if (this->Config.Algorithm == Method::BruteForce)
  {
    for (std::int64_t t = 0; t < ob.NumberOfTets; ++t)
    {
      if (!tb.TetDegenerate[static_cast<size_t>(t)] &&
        Contains(tb.TetBoxes[static_cast<size_t>(t)], p))
      {
        accept(static_cast<std::uint32_t>(t));
      }
    }
    return;
  }
  if (!tb.NearSkipped && !tb.Near.Covers(p))
  {
    return;
  }
  // Two passes over the levels: the first finds each level's bucket and
  // asks for its cache line, the second reads and scans them, so the
  // lookups of a vertex at several levels wait for memory together instead
  // of one after another.
  struct Lookup
  {
    const LevelInfo* Info;
    const Bucket* Slot;
    std::uint8_t Q[3];
  };
  std::array<Lookup, 16> lookups;
  size_t np = 0;
  const auto scan = [&](const Lookup& pr)
  {
    const Bucket& bk = *pr.Slot;
    if (bk.Stamp != tb.Stamp)
    {
      return;
    }
    // A tet's entries in one bucket are adjacent (filled tet by tet) or
    // merged (sorted buckets), so skipping a repeat of the previous tet
    // removes every duplicate that hash collisions between its own cells
    // could cause. Entries of other levels or whose quantised box misses the
    // vertex are filtered out; the narrow phase is exact, so the boxes only
    // need to be conservative.
    ScanBucket(
      tb.Entries, bk.Begin, bk.Count, pr.Info->Level, pr.Q, tb.SortedBuckets, bk.Width, accept);
  };
  // Whether this vertex can take the fixed-point way (ObjectTable::FixedQuery).
  bool fixed = tb.FixedQuery;
  for (int k = 0; k < 3; ++k)
  {
    const double m = std::abs(p[k]);
    fixed = fixed && m < tb.FixedMax && (m >= tb.FixedTiny || m == 0);
  }
  std::int64_t f[3] = { 0, 0, 0 };
  if (fixed)
  {
    for (int k = 0; k < 3; ++k)
    {
      f[k] = Grid::FloorToInt(p[k] * tb.FixedScale);
    }
  }
  for (const LevelInfo& li : tb.Levels)
  {
    if (!Contains(li.Bounds, p))
    {
      continue;
    }
    std::int64_t c[3];
    Lookup& pr = lookups[np++];
    if (fixed)
    {
      const int d = li.Level - tb.FixedBase;
      for (int k = 0; k < 3; ++k)
      {
        const std::int64_t g = f[k] >> d;
        c[k] = g >> 8;
        pr.Q[k] = static_cast<std::uint8_t>(g & 255);
      }
    }
    else
    {
      for (int k = 0; k < 3; ++k)
      {
        c[k] = CellAndQuant(li.Cells.Scaled(p[k]), pr.Q[k]);
      }
    }
    pr.Info = &li;
    pr.Slot = &tb.Buckets[tb.Mod(CellHash(c[0], c[1], c[2], li.Level))];
    __builtin_prefetch(pr.Slot);
    if (np == lookups.size())
    {
      std::for_each(lookups.begin(), lookups.end(), scan);
      np = 0;
    }
  }
  std::for_each(lookups.begin(), lookups.begin() + static_cast<std::ptrdiff_t>(np), scan);
}

void DetectorImpl::QueryTable(const std::vector<Object>& objects, int b)
{
  const ObjectTable& tb = this->Tables[static_cast<size_t>(b)];
  if (tb.Bounds.Lo[0] > tb.Bounds.Hi[0])
  {
    return; // nothing hashed
  }
  if (tb.VertexMode)
  {
    this->QueryVertices(objects, b);
    return;
  }
  const Object& ob = objects[static_cast<size_t>(b)];
  const std::vector<const double*>& near = tb.PartnerPoints;
  size_t runBegin = 0;
  for (const auto& run : tb.PartnerRuns)
  {
    // (Not a structured binding: lambdas may not capture those in C++17.)
    const int a = run.first;
    const size_t runEnd = run.second;
    const Object& oa = objects[static_cast<size_t>(a)];
    const std::int64_t n = static_cast<std::int64_t>(runEnd - runBegin);
    const size_t base = runBegin;
    runBegin = runEnd;
    if (n == 0 || !Overlap(this->Tables[static_cast<size_t>(a)].VertexBounds, tb.Bounds))
    {
      continue;
    }
    const bool brute = this->Config.Algorithm == Method::BruteForce;
    const auto work = [&](std::int64_t i0, std::int64_t i1)
    {
      Worker& w = this->Config.Threaded ? this->Workers.Local() : this->Serial;
      const auto c0 = Clock::now();
      w.Candidates.Clear();
      for (std::int64_t i = i0; i < i1; ++i)
      {
        const double* p = near[base + static_cast<size_t>(i)];
        this->Probe(objects, a, (p - oa.Points) / 3, p, b, w.Candidates);
      }
      const auto c1 = Clock::now();
      for (const Candidate& c : w.Candidates)
      {
        Contact out;
        const std::int64_t* tet = ob.Tets + 4 * c.TetId;
        const bool positive = brute ? Volume6(ob.Points + 3 * tet[0], ob.Points + 3 * tet[1],
                                        ob.Points + 3 * tet[2], ob.Points + 3 * tet[3]) > 0
                                    : tb.TetPositive[static_cast<size_t>(c.TetId)] != 0;
        if (InsideTet(ob.Points, tet, oa.Points + 3 * c.VertexId, positive, out.Barycentric))
        {
          out.VertexObject = a;
          out.VertexId = c.VertexId;
          out.TetObject = b;
          out.TetId = c.TetId;
          w.Contacts.push_back(out);
        }
      }
      w.Found += static_cast<std::int64_t>(w.Candidates.Size());
      w.LookupMs += std::chrono::duration<double, std::milli>(c1 - c0).count();
      w.NarrowMs += MsSince(c1);
    };
    if (!this->Config.Threaded || n <= 64)
    {
      work(0, n);
    }
    else
    {
      vtkSMPTools::For(0, n, 64, work);
    }
  }
}

Detector::Detector()
  : Impl(new DetectorImpl)
{
}

Detector::~Detector() = default;

void Detector::SetSettings(const Settings& s)
{
  this->Impl->Config = s;
  this->Impl->FixedTableSize =
    s.TableSize ? NextPrime(std::min<std::uint64_t>(s.TableSize, 1ULL << 31)) : 0;
}

const Settings& Detector::GetSettings() const
{
  return this->Impl->Config;
}

void Detector::SetPairEnabled(int a, int b, bool on)
{
  this->Impl->PairMask[DetectorImpl::Key(std::min(a, b), std::max(a, b))] = on;
}

void Detector::ResetPairMask()
{
  this->Impl->PairMask.clear();
}

bool Detector::IsPairEnabled(int a, int b) const
{
  return this->Impl->PairOn(a, b);
}

const Statistics& Detector::GetStatistics() const
{
  return this->Impl->Stats;
}

Status Detector::Detect(const std::vector<Object>& objects, std::vector<Contact>& contacts)
{
  DetectorImpl& d = *this->Impl;
  const auto t0 = Clock::now();
  d.Stats = Statistics();
  contacts.clear();
  Status st;
  const Settings& cfg = d.Config;
  if (cfg.Algorithm == Method::Uniform && cfg.CellSize > 0 && !std::isfinite(cfg.CellSize))
  {
    return { false, "cell size must be a finite positive number" };
  }

  // Validate every object that changed since it was last hashed (an
  // unchanged object was validated then), computing its vertex bounds in
  // the same pass; unchanged objects keep theirs.
  const size_t no = objects.size();
  d.Tables.resize(no);
  std::vector<char> unchanged(no, 0);
  size_t changed = 0;
  for (size_t o = 0; o < no; ++o)
  {
    const Object& obj = objects[o];
    const ObjectTable& tab = d.Tables[o];
    unchanged[o] = tab.Valid && obj.Version != 0 && tab.Version == obj.Version &&
      tab.TopologyVersion == obj.TopologyVersion && tab.Points == obj.Points &&
      tab.Tets == obj.Tets && tab.NumberOfPoints == obj.NumberOfPoints &&
      tab.NumberOfTets == obj.NumberOfTets;
    changed += unchanged[o] ? 0 : 1;
  }
  // Objects are independent here and below: with several changed objects,
  // the threads take whole objects (each object's data stays on one core).
  const bool byObject = cfg.Threaded && changed >= 2;
  std::vector<Status>& status = d.ObjectStatus;
  status.assign(no, Status());
  const auto validate = [&](size_t o)
  {
    if (!unchanged[o])
    {
      ObjectTable& tab = d.Tables[o];
      tab.Valid = false;
      tab.SortedValid = false;
      status[o] = DetectorImpl::Validate(objects[o], o, tab);
    }
  };
  d.ForObjects(byObject, no, validate);
  for (const Status& s : status)
  {
    if (!s.Ok)
    {
      return s;
    }
  }
  for (size_t o = 0; o < no; ++o)
  {
    d.Stats.TopologyTets += unchanged[o] ? 0 : d.Tables[o].TopologyTets;
  }

  // Uniform cell size: set, or the average edge length, frozen while the
  // object set keeps its sizes so that unchanged objects need no re-hash.
  double uniformSize = 0;
  if (cfg.Algorithm == Method::Uniform)
  {
    if (cfg.CellSize > 0)
    {
      uniformSize = cfg.CellSize;
    }
    else
    {
      bool sameSizes = d.FrozenSizes.size() == 2 * objects.size();
      for (size_t i = 0; sameSizes && i < objects.size(); ++i)
      {
        sameSizes = d.FrozenSizes[2 * i] == objects[i].NumberOfPoints &&
          d.FrozenSizes[2 * i + 1] == objects[i].NumberOfTets;
      }
      if (!sameSizes || d.FrozenUniformSize <= 0)
      {
        d.FrozenUniformSize = d.AverageEdge(objects);
        d.FrozenSizes.clear();
        for (const auto& o : objects)
        {
          d.FrozenSizes.push_back(o.NumberOfPoints);
          d.FrozenSizes.push_back(o.NumberOfTets);
        }
      }
      uniformSize = d.FrozenUniformSize;
    }
    if (!(uniformSize > 0))
    {
      uniformSize = 1.0; // no edges at all: nothing will be hashed
    }
    d.Stats.CellSize = uniformSize;
  }

  // Which objects' vertices can reach each object: enabled pairs whose
  // vertex bounds overlap (a cheap object-level broad phase).
  std::vector<std::vector<size_t>>& reaching = d.Reaching;
  reaching.resize(no);
  for (size_t o = 0; o < no; ++o)
  {
    reaching[o].clear();
    for (size_t a = 0; a < no; ++a)
    {
      if (objects[a].NumberOfPoints > 0 && objects[o].NumberOfTets > 0 &&
        Overlap(d.Tables[a].VertexBounds, d.Tables[o].VertexBounds) &&
        d.PairOn(static_cast<int>(a), static_cast<int>(o)))
      {
        reaching[o].push_back(a);
      }
    }
  }

  // Of each object that others query, made before the objects are
  // processed in parallel (which then only read them): the sorted index of
  // an unchanged one, the Morton order of a changed one's points (made once
  // per topology).
  std::vector<char> queried(no, 0);
  for (size_t o = 0; o < no; ++o)
  {
    for (size_t a : reaching[o])
    {
      queried[a] = 1;
    }
  }
  for (size_t a = 0; a < no; ++a)
  {
    if (!queried[a])
    {
      continue;
    }
    if (unchanged[a])
    {
      DetectorImpl::EnsureSorted(objects[a], d.Tables[a]);
    }
    else
    {
      std::int64_t begin = 0;
      std::int64_t end = 0;
      QueriedRange(objects[a], begin, end);
      DetectorImpl::EnsurePointOrder(objects[a], d.Tables[a], begin, end);
    }
  }

  std::vector<char>& rehashed = d.Rehashed;
  rehashed.assign(no, 0);
  const auto hashOne = [&](size_t o)
  {
    const Object& obj = objects[o];
    ObjectTable& tab = d.Tables[o];
    // The region of interest: the queried vertices of the partner objects
    // that lie inside this object's bounds, gathered once for the passes
    // below.
    Box roi;
    EmptyBox(roi);
    std::vector<const double*>& near = tab.PartnerPoints;
    near.clear();
    tab.PartnerRuns.clear();
    for (size_t a : reaching[o])
    {
      DetectorImpl::ForVerticesIn(objects[a], d.Tables[a], unchanged[a] != 0, tab.VertexBounds,
        [&](const double* p)
        {
          near.push_back(p);
          GrowPoint(roi, p);
        });
      tab.PartnerRuns.emplace_back(static_cast<int>(a), near.size());
    }
    const bool sameSettings = tab.BuiltMethod == static_cast<int>(cfg.Algorithm) &&
      tab.BuiltCellSize == uniformSize &&
      (d.FixedTableSize == 0 || d.FixedTableSize == tab.BuiltTableSize);
    const bool nothingToQuery = roi.Lo[0] > roi.Hi[0];
    // A table restricted to where the partners' vertices were still serves
    // an unchanged object when every vertex now queried lies in a cell it
    // covers.
    bool roiCovered = !tab.RoiUsed || nothingToQuery;
    if (!roiCovered && unchanged[o])
    {
      roiCovered = std::all_of(
        near.begin(), near.end(), [&tab](const double* p) { return tab.Reached.Covers(p); });
    }
    if (unchanged[o] && sameSettings && roiCovered && !tab.VertexMode)
    {
      if (tab.NearSkipped)
      {
        DetectorImpl::MarkNear(tab, true); // kept from now on
      }
      return;
    }
    // An object that changed is hashed only where it can be reached (the
    // cells of a grid over the region that hold partner vertices); one that
    // did not change but whose old region no longer suffices is hashed in
    // full, so that it can be kept while it stays still.
    const bool changedHashing = !unchanged[o] && cfg.Algorithm != Method::BruteForce;
    // The dense case of self-collision: when all of an object's vertices
    // query its own tets, every tet holds a queried vertex (its own) in its
    // AABB, so the region passes cannot cull anything and are skipped: all
    // tets are hashed, the table stays complete (kept while the object
    // does not change) and unsorted (it is remade every step).
    std::int64_t qb = 0;
    std::int64_t qe = 0;
    QueriedRange(obj, qb, qe);
    const bool allReached = changedHashing && !obj.QueryMask && qb == 0 &&
      qe == obj.NumberOfPoints &&
      std::find(reaching[o].begin(), reaching[o].end(), o) != reaching[o].end();
    const bool useRoi = changedHashing && !allReached;
    tab.OwnVerticesOnly = allReached && reaching[o].size() == 1;
    if (useRoi)
    {
      // An empty region covers nothing.
      tab.Reached.Reset(roi, ReachedCellShare * TypicalTetSide(tab.VertexBounds, obj.NumberOfTets));
      for (const double* p : near)
      {
        tab.Reached.Mark(p);
      }
      tab.Reached.Pair();
    }
    tab.Valid = false;
    tab.RoiUsed = false;
    const Status bs = d.Build(obj, tab, uniformSize, useRoi ? &roi : nullptr,
      useRoi && !nothingToQuery ? &tab.Reached : nullptr, !changedHashing);
    if (!bs.Ok)
    {
      status[o] = { false, "object " + std::to_string(o) + ": " + bs.Message };
      return;
    }
    tab.RoiUsed = useRoi;
    tab.Points = obj.Points;
    tab.Tets = obj.Tets;
    tab.NumberOfPoints = obj.NumberOfPoints;
    tab.NumberOfTets = obj.NumberOfTets;
    tab.Version = obj.Version;
    tab.TopologyVersion = obj.TopologyVersion;
    tab.BuiltMethod = static_cast<int>(cfg.Algorithm);
    tab.BuiltCellSize = uniformSize;
    tab.Valid = true;
    rehashed[o] = 1;
  };
  // Each object's table is hashed, then looked up by the partner vertices
  // gathered for it and the candidates tested, in one task: with threads,
  // the lookups into a small object's table overlap the hashing of a large
  // one.
  d.Serial.Reset();
  for (auto& w : d.Workers)
  {
    w.Reset();
  }
  std::vector<double>& phaseMs = d.PhaseMs;
  phaseMs.assign(no, 0.0);
  const auto tStage = Clock::now();
  const auto process = [&](size_t o)
  {
    const auto h0 = Clock::now();
    hashOne(o);
    phaseMs[o] = MsSince(h0);
    if (status[o].Ok)
    {
      d.QueryTable(objects, static_cast<int>(o));
    }
  };
  d.ForObjects(byObject, no, process);
  for (size_t o = 0; o < no; ++o)
  {
    if (!status[o].Ok)
    {
      return status[o];
    }
    d.Stats.RehashedObjects += rehashed[o];
    d.Stats.DegenerateTets += d.Tables[o].Degenerate;
    d.Stats.HashEntries += static_cast<std::int64_t>(
      d.Tables[o].VertexMode ? d.Tables[o].VX.size() : d.Tables[o].Entries.Size);
  }
  {
    std::vector<int> levels;
    for (const auto& tab : d.Tables)
    {
      for (const auto& li : tab.Levels)
      {
        levels.push_back(li.Level);
      }
    }
    std::sort(levels.begin(), levels.end());
    d.Stats.Levels = static_cast<int>(std::unique(levels.begin(), levels.end()) - levels.begin());
  }
  // Hashing, lookups and narrow-phase tests interleave (and overlap, with
  // threads): the stage's wall time is split between them as the time
  // spent in each. The merge and sort that follow count as narrow phase.
  double hashing = 0;
  for (const double ms : phaseMs)
  {
    hashing += ms;
  }
  double lookups = d.Serial.LookupMs;
  double narrow = d.Serial.NarrowMs;
  std::int64_t found = d.Serial.Found;
  size_t contactCount = d.Serial.Contacts.size();
  for (const auto& w : d.Workers)
  {
    lookups += w.LookupMs;
    narrow += w.NarrowMs;
    found += w.Found;
    contactCount += w.Contacts.size();
  }
  const auto t2 = Clock::now();
  const double stage = std::chrono::duration<double, std::milli>(t2 - tStage).count();
  const double spent = hashing + lookups + narrow;
  const double part = spent > 0 ? stage / spent : 0.0;
  d.Stats.BuildMs = std::chrono::duration<double, std::milli>(tStage - t0).count() + hashing * part;
  d.Stats.QueryMs = lookups * part;
  d.Stats.Candidates = found;

  // Merge, then a deterministic sort.
  contacts.reserve(contactCount);
  contacts.insert(contacts.end(), d.Serial.Contacts.begin(), d.Serial.Contacts.end());
  for (const auto& w : d.Workers)
  {
    contacts.insert(contacts.end(), w.Contacts.begin(), w.Contacts.end());
  }
  std::sort(contacts.begin(), contacts.end(), ContactLess);
  d.Stats.NarrowMs = narrow * part + MsSince(t2);
  d.Stats.Contacts = static_cast<std::int64_t>(contacts.size());
  d.Stats.TotalMs = MsSince(t0);
  return {};
}
} // namespace hss::collision
