// Preprocessing step of the collision response (the bisection backtracking
// of the paper's Algorithm I) and the geometric queries it needs: point in
// a tetrahedral object and the first surface triangle crossed by a segment.
// Plain C++ (GLM), no VTK; the query structure is rebuilt each step for
// deformable objects (over a region only) and once for rigid ones.
#ifndef hssBacktrack_h
#define hssBacktrack_h

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace hss::response
{
/// Uniform grid over an object's tets and surface triangles, hashed into
/// chained buckets with time stamps (built in linear time, never cleared, no
/// allocation once the vectors have grown).
class SurfaceQuery
{
public:
  /// points: all points (global ids); tets: 4 ids per tet; surface: outward
  /// triangles. Only elements overlapping [lo, hi] are kept when given.
  void Build(const glm::dvec3* points, const std::int64_t* tets, std::int64_t numberOfTets,
    const std::vector<std::array<std::int64_t, 3>>& surface, double cellSize,
    const glm::dvec3* lo = nullptr, const glm::dvec3* hi = nullptr);
  /// Point in any (kept) tet.
  bool Inside(const glm::dvec3& p) const;
  /// First crossing of the surface along a -> b: parameter t in [0, 1], the
  /// triangle index and its barycentric weights. False when none is crossed.
  bool FirstCrossing(
    const glm::dvec3& a, const glm::dvec3& b, double& t, std::int64_t& tri, double bary[3]) const;
  /// Surface triangle (kept) nearest to p, with the barycentric weights of the closest point.
  bool Nearest(const glm::dvec3& p, std::int64_t& tri, double bary[3]) const;
  glm::dvec3 Normal(std::int64_t tri) const; ///< outward unit normal
  glm::dvec3 SurfacePoint(std::int64_t tri, const double bary[3]) const;
  const std::array<std::int64_t, 3>& Triangle(std::int64_t tri) const
  {
    return (*this->Surface)[tri];
  }
  double GetCellSize() const { return this->Cell; }

private:
  std::uint64_t Key(long i, long j, long k) const;
  void CellRange(const glm::dvec3& lo, const glm::dvec3& hi, long r[6]) const;
  /// (cell key, element) entries chained per bucket of a power-of-two table.
  struct CellHash
  {
    std::vector<std::uint64_t> Keys;
    std::vector<std::int64_t> Ids, Next, Head;
    std::vector<std::int64_t> Big; ///< elements over too many cells: always visited
    std::vector<std::uint32_t> HeadStamp;
    std::uint32_t Stamp = 0;
    std::uint64_t Mask = 0;
    void Clear()
    {
      this->Keys.clear();
      this->Ids.clear();
      this->Big.clear();
    }
    void Link();
  };
  template<typename F>
  void ForCells(const CellHash& hash, const long r[6], F&& f) const;

  const glm::dvec3* Points = nullptr;
  const std::int64_t* Tets = nullptr;
  const std::vector<std::array<std::int64_t, 3>>* Surface = nullptr;
  double Cell = 1;
  glm::dvec3 Origin{ 0.0 };
  CellHash TetCells, TriCells;
  std::vector<std::int64_t> KeptTris;
  mutable std::vector<std::int64_t> Seen;
  mutable std::int64_t Stamp = 0;
};

struct BacktrackSettings
{
  int StepAmount = 10;  ///< largest number of bisection steps
  double Epsilon = 0.0; ///< stop once the bracket is shorter (m); 0: never
};

struct BacktrackResult
{
  bool Hit = false;         ///< a surface crossing was found
  bool Tunnelled = false;   ///< the end point is outside: passed through
  glm::dvec3 Point{ 0.0 };  ///< contact point (on the crossed face's side of the motion)
  glm::dvec3 Normal{ 0.0 }; ///< outward normal of the crossed face
  double Depth = 0;         ///< penetration depth along the motion (m)
  double ErrorBound = 0;    ///< |motion| 2^-steps (0 for an exact crossing)
  int Steps = 0;
  std::int64_t Face = -1; ///< crossed surface triangle
  double Bary[3] = { 0, 0, 0 };
};

/// Backtracks a vertex from its last collision-free position `from` to its
/// current position `to` against the object of `query`.
BacktrackResult Backtrack(const SurfaceQuery& query, const glm::dvec3& from, const glm::dvec3& to,
  const BacktrackSettings& settings);
} // namespace hss::response

#endif
