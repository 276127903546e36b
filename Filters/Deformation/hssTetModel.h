// Tetrahedral soft-tissue model in SI units (m, kg, s, N). Each body has one
// elastic law (Material::Model): the FEM laws of hssFemElement.h set by
// Young's modulus and Poisson's ratio (corotational linear, stable
// neo-Hookean), or, the default, the geometric energies of Teschner et al.
// 2004 (not a continuum law: no Young's modulus or Poisson's ratio gives
// them): distance (edges), volume (tets) and area (surface
// triangles) preservation, each with its own stiffness. Constraint functions
// are the normalised ones of that paper, C_D = (|x_j - x_i| - D0) / D0,
// C_V = (V - V0) / V0, C_A = (A - A0) / A0; each element's energy is
// E = 1/2 k w C^2 with the element's rest measure as weight (w = D0^3, V0,
// A0^1.5), so every stiffness is a modulus in Pa and the model keeps its
// dynamics when the scene is scaled. Lumped masses from a density,
// mass-proportional damping, fixed vertices, and "anchors" (zero-rest-length
// or one-sided normal springs from a material point to a moving target) that
// the collision response inserts and that every integrator treats like its
// own elements.
//
// Integrators: XPBD (Gauss-Seidel over all constraints, compliance 1 / (k w);
// an FEM tet is one constraint C = sqrt(2 V Psi) of compliance 1, whose
// converged solve applies the FEM forces), backward Euler solved by Newton's
// method with a matrix-free conjugate-gradient solve per Newton step
// (Gauss-Newton stiffness for the Teschner energies, the FEM stiffness of
// hssFemElement.h; one Newton step is the linearised backward Euler of
// earlier versions), both stable for stiff settings at 1 ms and 33 ms; and
// explicit Verlet (symplectic Euler form) for comparison only: it is
// unstable beyond dt ~ 2 sqrt(m / k). SolveStatic() finds the equilibrium of
// the same energy (Newton, CG, backtracking on the energy).
//
// Per-element data (the FEM rest shape inverse, volume and Lame parameters
// included) lives in the element records (Tet), so that removing or adding
// tets only has to update those records.
//
// Plain C++ with GLM (a SweepPartner thread for the XPBD sweep's two parts); no
// allocation inside Step() after the first call of a given size. Not
// thread-safe: one model per thread.
#ifndef hssTetModel_h
#define hssTetModel_h

#include "hssFemElement.h"
#include "hssSweepPartner.h"
#include "hssXpbdFemBatch.h"
#include "hssXpbdKernels.h"

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hss::deform
{
struct Material
{
  double Density = 1050.0;          ///< kg / m^3 (soft tissue)
  double DistanceStiffness = 3.0e3; ///< Pa
  double VolumeStiffness = 3.0e4;   ///< Pa
  double AreaStiffness = 1.0e3;     ///< Pa
  double Damping = 5.0;             ///< 1 / s, mass-proportional
  /// Teschner: the three stiffnesses above; the FEM laws: E and nu below
  /// (the stiffnesses are then unused).
  MaterialModel Model = MaterialModel::Teschner;
  double YoungsModulus = 3.0e3; ///< Pa (FEM laws)
  double PoissonRatio = 0.45;   ///< -1 < nu < 0.5 (FEM laws)
};

enum class Integrator : int
{
  XPBD = 0,
  ImplicitEuler = 1,
  Verlet = 2
};
const char* IntegratorName(Integrator m);
/// Parses "xpbd", "implicit" / "implicit-euler" / "backward-euler", "verlet".
bool ParseIntegrator(const std::string& name, Integrator& m);

struct IntegratorSettings
{
  Integrator Method = Integrator::XPBD;
  int Iterations = 10;     ///< XPBD iterations, or CG iteration limit (x 5)
  double Tolerance = 1e-6; ///< CG relative residual
  int Substeps = 1;        ///< each Step() is split into this many sub-steps
  /// Backward Euler: Newton steps per sub-step (1: the linearised step); the
  /// solve ends early when the momentum residual falls to NewtonTolerance
  /// times the first one.
  int NewtonIterations = 1;
  double NewtonTolerance = 1e-6;
  /// XPBD: threads of the constraint sweep (1: serial; any other value: its
  /// two parts on two threads, the second a SweepPartner, where the machine
  /// has two CPUs or more and the parts hold 2048 constraints or more). The
  /// result is the same bit for bit whatever the count (hssXpbdKernels.h).
  /// Default 1: in the app the second CPU renders.
  int Threads = 1;
};

/// What the last nonlinear solve did (Step() with backward Euler: its last
/// sub-step; SolveStatic()).
struct SolveReport
{
  int NewtonIterations = 0; ///< Newton steps taken
  int LinearIterations = 0; ///< CG iterations, all Newton steps together
  /// Norm of the residual before the first and after the last Newton step:
  /// the momentum residual |h f(x+, v+) - M (v+ - v)| (N s) for backward
  /// Euler, the force residual |f(x)| (N) for SolveStatic(); free vertices.
  /// After a single linearised step the final residual is not evaluated (-1).
  double InitialResidual = 0;
  double Residual = -1;
  /// Residual <= tolerance * InitialResidual (backward Euler: or below 1e-12
  /// of |h f| + |M v+|, or of |(M + h^2 K) x| / h with K's diagonal, where it
  /// is rounding: a body at rest converges)
  bool Converged = false;
};

/// A spring from a material point (weights over up to 4 vertices) to a target.
struct Anchor
{
  enum Kind : int
  {
    ZeroLength = 0, ///< f = -k (p - target)
    Normal = 1,     ///< one-sided: f = k max(0, -n.(p - target)) n, damped along n
    /// Rigid and one-sided (a contact): the solve holds n.(p - target) >= 0
    /// with whatever force f = lambda n, lambda >= 0, that takes; no spring,
    /// Stiffness and Damping unused. XPBD: a constraint of compliance 0;
    /// backward Euler: a constraint of each linear solve (SolveConstrained);
    /// Verlet and SolveStatic ignore it. Its force is AnchorAppliedForce().
    Contact = 2
  };
  std::int64_t Vertex[4] = { -1, -1, -1, -1 };
  double Weight[4] = { 0, 0, 0, 0 };
  glm::dvec3 Target{ 0.0 };
  glm::dvec3 Direction{ 0.0 }; ///< unit n for Normal anchors
  double Stiffness = 0;        ///< N / m
  double Damping = 0;          ///< N s / m, along n (Normal anchors only)
  int Type = ZeroLength;
};

class TetModel
{
public:
  /// Adds a body. `fixed` (optional, n flags) marks vertices that never move.
  /// Returns the body's index; its vertices start at BodyOffset(index).
  int AddBody(const double* points, std::int64_t numberOfPoints, const std::int64_t* tets,
    std::int64_t numberOfTets, const Material& material, const std::uint8_t* fixed = nullptr);
  /// A distance spring (N/m) holding global vertices i and j at their current distance.
  void AddAttachment(std::int64_t i, std::int64_t j, double stiffness);
  /// Builds edges, surface triangles and masses. False with a message on bad input.
  bool Finalize(std::string* error = nullptr);

  void SetSettings(const IntegratorSettings& s) { this->Settings = s; }
  const IntegratorSettings& GetSettings() const { return this->Settings; }
  /// Multiplies every element stiffness of a body (e.g. a stiffness sweep).
  void SetBodyMaterial(int body, const Material& m);
  const Material& GetBodyMaterial(int body) const { return this->Bodies[body].Mat; }

  /// Advances by dt. `external` (optional) holds NumberOfPoints forces (N);
  /// anchors set with SetAnchors() act during the step.
  void Step(double dt, const glm::dvec3* external = nullptr);
  /// A Step() is coming: with a two-thread XPBD sweep, the second thread
  /// wakes now, so that its wake-up overlaps the caller's work before the
  /// step (the cut, the contacts) instead of delaying the sweep.
  void PrepareStep();
  /// Sweeps whose second part ran on the second thread, and those the
  /// calling thread ran whole because that thread was late.
  std::uint64_t GetSweepsShared() const;
  std::uint64_t GetSweepsAlone() const;
  void SetAnchors(const std::vector<Anchor>& anchors);
  const std::vector<Anchor>& GetAnchors() const { return this->Anchors; }
  /// Force (on the material point) of anchor i at the current state (a
  /// Contact anchor has none of its own: zero).
  glm::dvec3 AnchorForce(const Anchor& a) const;
  /// Mean force each anchor applied to its material point during the last
  /// Step(), as the integrator applied it (XPBD: the constraint impulse; the
  /// others: the force they evaluated). Work on the model = force . motion.
  glm::dvec3 AnchorAppliedForce(size_t i, double dt) const
  {
    return i < this->AnchorImpulse.size() && dt > 0 ? this->AnchorImpulse[i] / dt : glm::dvec3(0.0);
  }

  /// Static equilibrium of the elastic energy, `external` forces (optional,
  /// NumberOfPoints entries, dead loads) and the anchors, from the current
  /// positions: Newton steps (at most maxIterations, CG to the settings'
  /// Tolerance, at most cgIterations each) with a backtracking line search
  /// on the total energy, until |residual| <= tolerance * |initial residual|.
  /// Velocities are set to zero. True when converged.
  bool SolveStatic(const glm::dvec3* external, int maxIterations, double tolerance,
    int cgIterations = 10000, SolveReport* report = nullptr);
  const SolveReport& GetLastSolve() const { return this->LastSolve; }

  /// Internal elastic forces f = -dE/dx (anchors excluded), NumberOfPoints entries.
  void ComputeElasticForces(std::vector<glm::dvec3>& f) const;
  /// Elastic forces on the listed vertices only (out[i] for ids[i]), from the
  /// elements incident to them: the same values ComputeElasticForces gives.
  void ComputeElasticForcesAt(
    const std::int64_t* ids, size_t count, std::vector<glm::dvec3>& out) const;
  /// Kinetic energy of the listed vertices plus the elastic energy of every
  /// element incident to them (each element once): how a change confined to
  /// these vertices changes the total energy, at the cost of their neighbourhood.
  double LocalEnergy(const std::int64_t* ids, size_t count) const;
  double PotentialEnergy() const; ///< elastic energy (J), anchors excluded
  /// XPBD's stored energy: the energy of the elastic forces its last solve
  /// applied, sum over constraints of 1/2 alpha f^2 with f = lambda / h^2 and
  /// alpha the constraint's compliance (anchors excluded). A converged solve
  /// satisfies C = -alpha f, where this equals PotentialEnergy(); an
  /// iteration-limited one leaves part of C without a force behind it (a
  /// position error the next steps project out at the solver's rate), which
  /// PotentialEnergy() counts at the nominal stiffness and this does not.
  /// Negative when no XPBD solve happened since Finalize() / ResetToRest().
  double ForceEnergy() const;
  double KineticEnergy() const; ///< J
  /// Largest |x - rest| (m).
  double MaxDisplacement() const;
  /// True when every position and velocity is finite.
  bool IsFinite() const;
  void ResetToRest();

  // ---- topology edits (cutting, hssTetCut.h) ----
  /// Room for `count` more points after body b's own (call after AddBody,
  /// before Finalize). Until EditBody() uses them they are fixed, in no
  /// element, at the body's first point.
  void ReserveBodyPoints(int body, std::int64_t count);
  std::int64_t BodyReserve(int b) const { return this->Bodies[b].Reserve; }
  /// One cut step on body b, in the body's local ids. The new points are
  /// appended to the body (from its reserve); `tets` is the body's whole
  /// tet list after the step (4 ids each), of which only the slots in
  /// `changed` (sorted) and the slots past the new count (removed) differ
  /// from the last one. Masses, rest state and the energies of the touched
  /// tets, their edges and their surface triangles are updated; the rest
  /// stays. False, changing nothing, when the reserve is exhausted, an id is
  /// out of range or a new tet is flat or inverted.
  struct BodyEdit
  {
    std::vector<glm::dvec3> NewRest, NewPosition, NewVelocity;
    std::vector<std::uint8_t> NewFixed;
    const std::int64_t* Tets = nullptr;
    std::int64_t NumberOfTets = 0;
    std::vector<std::int64_t> Changed;
    /// >= 0: the body keeps only its first KeepPoints points after the edit
    /// (the others go back to the reserve; no tet may name them): undoing cuts.
    std::int64_t KeepPoints = -1;
  };
  bool EditBody(int body, const BodyEdit& edit, std::string* error = nullptr);
  /// Builds body b's edit maps now (EditBody() would on its first call:
  /// linear in the body, so a physics thread does it before it starts).
  void PrepareEdits(int body)
  {
    if (this->Finalized && body >= 0 && body < this->GetNumberOfBodies())
    {
      this->BuildEditIndex(body);
    }
  }
  /// Surface triangles of body b added and removed by the last EditBody()
  /// (global ids; a removed one as it was, an added one outward).
  const std::vector<std::array<std::int64_t, 3>>& LastSurfaceAdded() const
  {
    return this->SurfaceAdded;
  }
  const std::vector<std::array<std::int64_t, 3>>& LastSurfaceRemoved() const
  {
    return this->SurfaceRemoved;
  }

  std::int64_t GetNumberOfPoints() const { return static_cast<std::int64_t>(this->X.size()); }
  int GetNumberOfBodies() const { return static_cast<int>(this->Bodies.size()); }
  std::int64_t BodyOffset(int b) const { return this->Bodies[b].Offset; }
  std::int64_t BodyNumberOfPoints(int b) const { return this->Bodies[b].NumberOfPoints; }
  /// Local (0-based within the body) tet ids of body b, 4 per tet.
  const std::vector<std::int64_t>& BodyTets(int b) const { return this->Bodies[b].LocalTets; }
  /// Surface triangles (global vertex ids, outward orientation) of body b.
  const std::vector<std::array<std::int64_t, 3>>& BodySurface(int b) const
  {
    return this->Bodies[b].Surface;
  }

  std::vector<glm::dvec3>& Positions() { return this->X; }
  const std::vector<glm::dvec3>& Positions() const { return this->X; }
  std::vector<glm::dvec3>& Velocities() { return this->V; }
  const std::vector<glm::dvec3>& RestPositions() const { return this->X0; }
  const std::vector<double>& InverseMasses() const { return this->InvMass; }
  const std::vector<double>& Masses() const { return this->Mass; }
  /// The XPBD schedule (hssXpbdKernels.h): packed constraints in the two
  /// parallel parts and in the serial group (holes left by edits included).
  void GetXpbdSchedule(std::size_t& parallel, std::size_t& serial) const;
  /// The vertices that are not cut reserve (placeholders that are fixed,
  /// at rest and in no element), as ranges [Begin, End), body b's the b-th.
  /// A step's per-vertex loops run over these only; they are kept by
  /// ScheduleXPBD() and EditBody().
  struct LiveRange
  {
    std::size_t Begin, End;
  };
  /// Calls f(begin, end) for each range of non-reserve vertices, in order.
  template<class F>
  void ForLiveVertices(F&& f) const
  {
    if (this->LiveFor != this->X.size())
    {
      f(std::size_t(0), this->X.size());
      return;
    }
    for (const LiveRange& r : this->LiveVertices)
    {
      f(r.Begin, r.End);
    }
  }
  /// FEM entries (holes not counted) in vertex-disjoint batches of
  /// xpbd::FemLanes, and those projected one by one.
  void GetXpbdFemBatching(std::size_t& batched, std::size_t& single) const;
  /// The invariant the parallel sweep rests on: every constraint in part p
  /// has all its vertices in part p (so the parts share no vertex), and the
  /// packed <-> element maps agree. False with the first violation named.
  bool CheckXpbdSchedule(std::string* why = nullptr) const;
  /// Elements skipped because their rest measure was (near) zero.
  std::int64_t GetNumberOfDegenerateElements() const { return this->Degenerate; }

private:
  struct Body
  {
    std::int64_t Offset = 0;
    std::int64_t NumberOfPoints = 0;
    std::int64_t Reserve = 0; ///< placeholder points after NumberOfPoints (cutting)
    std::vector<std::int64_t> LocalTets;
    std::vector<std::array<std::int64_t, 3>> Surface;
    Material Mat;
  };
  struct EditIndex; ///< per-body maps for EditBody (hssTetModelEdit.cxx)
  std::vector<std::shared_ptr<EditIndex>> EditIndices;
  std::vector<std::array<std::int64_t, 3>> SurfaceAdded, SurfaceRemoved;
  void BuildEditIndex(int body);
  // Element upkeep shared by UpdateStiffness() and EditBody(): one element's
  // stiffness fields, and its entry in the packed arrays (added, rewritten or
  // taken out); each element knows its packed index (-1: not packed).
  void RefreshEdge(size_t e);
  void RefreshTet(size_t t);
  void RefreshTri(size_t f);
  bool FemMovable(size_t t) const;
  void SyncEdge(size_t e);
  void SyncTet(size_t t);
  void SyncTri(size_t f);
  std::vector<std::int32_t> EdgeHot, TetHot, TetFem, TriHot;         ///< element -> packed index
  std::vector<std::int32_t> HotEdgeOf, HotTetOf, HotFemOf, HotTriOf; ///< packed index -> element
  // Vertex -> element codes (BuildIncidence): an edge is its index, a tet
  // TetCode + index, a triangle TriCode + index; each vertex's range
  // [IncidenceStart[v], IncidenceStart[v + 1]) holds IncidenceCount[v] codes
  // and room for more (topology edits change it in place).
  static constexpr std::int64_t TetCode = std::int64_t(1) << 40;
  static constexpr std::int64_t TriCode = std::int64_t(1) << 41;
  std::vector<std::int64_t> IncidenceCount;
  void IncAdd(std::int64_t v, std::int64_t code);
  void IncRemove(std::int64_t v, std::int64_t code);
  void IncReplace(std::int64_t v, std::int64_t from, std::int64_t to);
  struct Edge
  {
    std::int64_t I, J;
    double Rest;           ///< m
    double Spring;         ///< N/m (k D0 for material edges)
    int Body;              ///< -1 for attachments
    double Compliance = 0; ///< 1 / Spring
    double WSum = 0;       ///< sum of the inverse masses (0: nothing to move)
  };
  struct Tet
  {
    std::int64_t V[4];
    double Rest; ///< V0
    double Kappa;
    int Body;
    double Compliance = 0, InvRest6 = 0; ///< 1 / Kappa, 1 / (6 V0)
    bool Movable = false;                ///< any vertex free and Kappa > 0
    bool IsFem = false;                  ///< the body has an FEM law: Fem below, Kappa 0
    fem::Element Fem{};                  ///< rest shape inverse, volume, Lame parameters
  };
  struct Tri
  {
    std::int64_t V[3];
    double Rest; ///< A0
    double Kappa;
    int Body;
    double Compliance = 0, InvRest = 0; ///< 1 / Kappa, 1 / A0
    bool Movable = false;
  };

  // The packed XPBD constraints in schedule order (hssXpbdKernels.h): the
  // groups of each array and the part of each vertex (-1: serial only).
  using HotEdge = xpbd::Edge;
  using HotTet = xpbd::Tet;
  using HotTri = xpbd::Tri;
  using HotFem = xpbd::FemTet;
  xpbd::Groups EdgeGroups{}, TetGroups{}, TriGroups{}, FemGroups{};
  /// Per group, how many FEM entries from its start are in batches of
  /// xpbd::FemLanes vertex-disjoint tets (hssXpbdFemBatch.h).
  xpbd::Groups FemBatched{};
  /// The batches' packed rest data (xpbd::FemBatchRest), group by group:
  /// group g's batch b is FemRest[FemRestBase[g] + b]. Kept equal to the
  /// entries by ScheduleXPBD() and SyncTet() (CheckXpbdSchedule checks it).
  std::vector<xpbd::FemBatchRest> FemRest;
  xpbd::Groups FemRestBase{};
  void PackFemRest();
  /// Re-packs the lane of packed FEM entry h, if it is batched.
  void RepackFemLane(std::int32_t h);
  /// Edits append the FEM entries they make or move to the serial group,
  /// unbatched. Once that tail has grown to FemTailBatchAt entries and to
  /// twice what the last call left unbatched, its live entries are batched
  /// (BatchFemTets) after the group's batches, holes dropped.
  void BatchFemTail();
  static constexpr std::size_t FemTailBatchAt = 8 * xpbd::FemLanes;
  std::size_t FemTailLeft = 0; ///< entries BatchFemTail() left unbatched
  /// The packed constraints' ids are sweep slots, not vertex ids: ScheduleXPBD
  /// numbers the vertices part by part (part 0, part 1, the rest), so that
  /// the two threads of a parallel sweep write disjoint ranges of SlotX
  /// instead of interleaved cache lines of X. The order of the projections,
  /// and so every result, does not depend on it.
  std::vector<std::int32_t> Slot;       ///< vertex -> slot
  std::vector<std::int32_t> SlotVertex; ///< slot -> vertex
  std::vector<glm::dvec3> SlotX;        ///< the sweep's positions, by slot
  std::vector<double> SlotW;            ///< the sweep's inverse masses, by slot
  std::vector<std::int8_t> VertexPart;  ///< by slot
  /// Orders the packed arrays into the parallel schedule (after packing).
  void ScheduleXPBD();
  bool FitsPart(std::size_t h, const xpbd::Groups& g, const std::int32_t* v, int k) const;
  /// FitsPart for an FEM entry, and no vertex shared with its batch.
  bool FitsFem(std::size_t h, const std::int32_t* v) const;
  std::vector<HotEdge> HotEdges;
  std::vector<HotTet> HotTets;
  std::vector<HotTri> HotTris;
  std::vector<HotFem> HotFems;           ///< movable FEM tets
  std::vector<glm::dvec3> AnchorImpulse; ///< per anchor, over the last Step()
  std::vector<double> EdgeFactors;       ///< alpha, 1 / (WSum + alpha) per hot edge at EdgeStepH
  double EdgeStepH = 0;
  void UpdateStiffness();
  void StepXPBD(double dt, const glm::dvec3* external);
  /// Whether StepXPBD sweeps its two parts on two threads.
  bool SweepsInParallel() const;
  /// The second thread of the sweep; a copied model starts without one.
  struct PartnerHolder
  {
    PartnerHolder() = default;
    PartnerHolder(const PartnerHolder&) {}
    PartnerHolder& operator=(const PartnerHolder&) { return *this; }
    PartnerHolder(PartnerHolder&&) noexcept = default;
    PartnerHolder& operator=(PartnerHolder&&) noexcept = default;
    std::unique_ptr<SweepPartner> P;
  } Partner;
  void StepImplicit(double dt, const glm::dvec3* external);
  void StepVerlet(double dt, const glm::dvec3* external);
  void AddForces(std::vector<glm::dvec3>& f, const glm::dvec3* external, bool anchors) const;
  /// The geometry K(x) depends on, for the current positions: edge
  /// directions and clamped transverse factors (< 0: zero-length edge, no
  /// stiffness), tet volume and triangle area gradients. MultiplyStiffness
  /// reads it, so positions must not change in between.
  void UpdateStiffnessGeometry();
  void MultiplyStiffness(const std::vector<glm::dvec3>& p, std::vector<glm::dvec3>& out) const;
  /// Preconditioned CG for A x = b from x = 0 (A through `apply`, Jacobi
  /// `diag`); stops at rr <= tol^2 |b|^2, maxIt or non-positive curvature.
  /// b is overwritten with the residual. Returns the iterations done.
  template<class Apply>
  int ConjugateGradient(Apply&& apply, const std::vector<double>& diag, std::vector<glm::dvec3>& b,
    std::vector<glm::dvec3>& x, double tol, int maxIt);
  /// A scalar estimate of each vertex's stiffness diagonal (elements and
  /// anchors; geometry of UpdateStiffnessGeometry), NumberOfPoints entries.
  void StiffnessDiagonal(std::vector<double>& diag) const;
  double AnchorEnergy() const;
  double VertexDamping(std::int64_t i) const;
  /// Body by body, its vertices that are not cut reserve; the sweep slots
  /// that are not (ForLiveVertices).
  std::vector<LiveRange> LiveVertices, LiveSlots;
  std::size_t LiveFor = 0; ///< the vertex count the ranges were made for
  void UpdateLiveRanges();

  IntegratorSettings Settings;
  std::vector<Body> Bodies;
  std::vector<int> VertexBody;
  std::vector<glm::dvec3> X, V, X0;
  std::vector<double> Mass, InvMass;
  std::vector<std::uint8_t> Fixed;
  std::vector<Edge> Edges;
  std::vector<Tet> Tets;
  std::vector<Tri> Tris;
  std::vector<Anchor> Anchors;
  std::vector<std::array<std::int64_t, 3>> PendingAttach; // i, j, stiffness bits
  std::vector<double> PendingAttachK;
  std::int64_t Degenerate = 0;
  bool Finalized = false;
  // Vertex -> incident element codes (see TetCode), built by Finalize():
  // vertex v's codes at Incidence[IncidenceStart[v] + 0 .. IncidenceCount[v]),
  // with room up to IncidenceRoom[v] (a full range moves to the end).
  std::vector<std::int64_t> IncidenceStart, Incidence, IncidenceRoom;
  double ElementEnergy(std::int64_t e) const;
  void BuildIncidence();
  // scratch
  mutable std::vector<std::uint32_t> EdgeStamp, TetStamp, TriStamp, VertexStamp;
  mutable std::uint32_t Stamp = 0;
  std::vector<glm::dvec3> F, R, P, Ap, Z, Xp, Q, Dv, Vs, Acc;
  std::vector<double> Diag;
  std::vector<glm::dvec3> EdgeU;               ///< see UpdateStiffnessGeometry
  std::vector<double> EdgeT;                   ///< see UpdateStiffnessGeometry
  std::vector<std::array<glm::dvec3, 4>> TetG; ///< see UpdateStiffnessGeometry
  std::vector<std::array<glm::dvec3, 3>> TriG; ///< see UpdateStiffnessGeometry
  std::vector<fem::Linearization> FemL;        ///< per tet, see UpdateStiffnessGeometry
  bool HasFem = false;
  SolveReport LastSolve;
  std::vector<double> Lambda;
  double LambdaH = 0; ///< sub-step of the multipliers in Lambda (0: none)
  // Contact anchors in the backward Euler step (SolveConstrained).
  /// The linear solve A dv = b (CG, as ConjugateGradient) with the Contact
  /// anchors as constraints n.(p(x+) - target) >= 0 on the end positions
  /// x+ = base + h dv: base = x + h v for the first Newton step, x+ for the
  /// later ones (`first`). Active set over the contacts (released where the
  /// multiplier would pull), each pass a CG projected onto the active
  /// constraints (Gould, Hribar and Nocedal 2001) with the Jacobi
  /// preconditioner. Leaves the contacts' forces in ContactAnchorForce.
  template<class Apply>
  int SolveConstrained(Apply&& apply, const std::vector<double>& diag, std::vector<glm::dvec3>& b,
    std::vector<glm::dvec3>& x, double h, bool first, int maxIt);
  std::vector<glm::dvec3> ContactAnchorForce;        ///< per anchor, the last solve's contact force
  std::vector<std::int32_t> ContactRows;             ///< anchor index of each active constraint
  std::vector<double> ContactS, ContactMu, ContactU; ///< C D^-1 C^T (factored) etc.
  std::vector<double> ContactMuSum; ///< the multipliers the residual updates took out of r
  std::vector<glm::dvec3> ContactY, ContactG, ContactR, ContactQ, ContactB; ///< scratch
  std::vector<std::int32_t> ContactCandidates;
  std::vector<std::uint8_t> ContactActive, ContactDependent;
  std::vector<std::uint8_t>
    ContactStepState; ///< per anchor, its state at the last solve of the step
  /// z = D^-1 (r - C^T mu), mu = S^-1 C D^-1 r: the preconditioned residual
  /// projected onto the active constraints' null space. r becomes r - C^T mu
  /// (the residual update), mu is added to ContactMuSum.
  void ProjectContacts(std::vector<glm::dvec3>& r, const std::vector<double>& diag, double h,
    std::vector<glm::dvec3>& z);
  void SolveContactMatrix(std::vector<double>& v) const; ///< S y = v, y in v
};
} // namespace hss::deform

#endif
