// TetModel's XPBD schedule: the packed constraint arrays reordered into two
// parallel parts and a serial group (hssXpbdKernels.h), the FEM tets of
// each group batched (hssXpbdFemBatch.h).
#include "hssTetModel.h"
#include "hssXpbdFemBatch.h"

#include <algorithm>
#include <string>

namespace hss::deform
{
namespace
{
/// Reorders packed array `hot` from `begin` on (and its packed -> element
/// map `of`, and the element -> packed map `at`): entry begin + i becomes
/// the old begin + order[i]; the array ends after them (the entries `order`
/// leaves out are dropped).
template<class Hot>
void Permute(std::vector<Hot>& hot, std::vector<std::int32_t>& of, std::vector<std::int32_t>& at,
  const std::vector<std::int32_t>& order, size_t begin = 0)
{
  std::vector<Hot> h(order.size());
  std::vector<std::int32_t> o(order.size());
  for (size_t i = 0; i < order.size(); ++i)
  {
    h[i] = hot[begin + order[i]];
    o[i] = of[begin + order[i]];
    if (o[i] >= 0)
    {
      at[o[i]] = static_cast<std::int32_t>(begin + i);
    }
  }
  hot.resize(begin);
  of.resize(begin);
  hot.insert(hot.end(), h.begin(), h.end());
  of.insert(of.end(), o.begin(), o.end());
}
} // namespace

void TetModel::GetXpbdSchedule(std::size_t& parallel, std::size_t& serial) const
{
  parallel = this->EdgeGroups[xpbd::Parts] + this->TetGroups[xpbd::Parts] +
    this->TriGroups[xpbd::Parts] + this->FemGroups[xpbd::Parts];
  serial = this->HotEdges.size() + this->HotTets.size() + this->HotTris.size() +
    this->HotFems.size() - parallel;
}

void TetModel::GetXpbdFemBatching(std::size_t& batched, std::size_t& single) const
{
  batched = single = 0;
  for (int g = 0; g <= xpbd::Parts; ++g)
  {
    const size_t start = this->FemGroups[g];
    const size_t end = g < xpbd::Parts ? this->FemGroups[g + 1] : this->HotFems.size();
    for (size_t h = start; h < end; ++h)
    {
      if (this->HotFems[h].V[0] >= 0)
      {
        (h < start + this->FemBatched[g] ? batched : single) += 1;
      }
    }
  }
}

bool TetModel::CheckXpbdSchedule(std::string* why) const
{
  auto fail = [&](const std::string& m)
  {
    if (why)
    {
      *why = m;
    }
    return false;
  };
  auto check = [&](const char* kind, const xpbd::Groups& g, size_t size,
                 const std::vector<std::int32_t>& of, const std::vector<std::int32_t>& at,
                 auto&& ids, int k) -> bool
  {
    if (g[xpbd::Parts] > size || of.size() != size)
    {
      return fail(std::string(kind) + ": groups or map do not match the packed array");
    }
    for (size_t h = 0; h < size; ++h)
    {
      const std::int32_t* v = ids(h);
      if (v[0] < 0)
      {
        if (of[h] >= 0)
        {
          return fail(std::string(kind) + " " + std::to_string(h) + ": a hole with an element");
        }
        continue;
      }
      if (of[h] < 0 || static_cast<size_t>(of[h]) >= at.size() ||
        at[of[h]] != static_cast<std::int32_t>(h))
      {
        return fail(
          std::string(kind) + " " + std::to_string(h) + ": packed <-> element maps differ");
      }
      if (!this->FitsPart(h, g, v, k))
      {
        return fail(std::string(kind) + " " + std::to_string(h) + " in part " +
          std::to_string(xpbd::GroupOf(g, h)) + " has a vertex outside it");
      }
    }
    return true;
  };
  // The slots are a numbering of the vertices, part 0's first, then part
  // 1's, then the rest: the parts write disjoint ranges of the sweep's
  // positions.
  if (this->Slot.size() != this->X.size() || this->SlotVertex.size() != this->X.size())
  {
    return fail("the slots do not number every vertex");
  }
  int rank = 0;
  for (size_t s = 0; s < this->SlotVertex.size(); ++s)
  {
    const std::int32_t v = this->SlotVertex[s];
    if (v < 0 || static_cast<size_t>(v) >= this->Slot.size() ||
      this->Slot[v] != static_cast<std::int32_t>(s))
    {
      return fail("slot " + std::to_string(s) + ": vertex <-> slot maps differ");
    }
    const int p = s < this->VertexPart.size() ? this->VertexPart[s] : -1;
    const int r = p < 0 ? 2 : p;
    if (r < rank)
    {
      return fail("slot " + std::to_string(s) + " of part " + std::to_string(p) +
        " after a slot of a later part");
    }
    rank = r;
  }
  // Each FEM batch lies in its group and its tets share no vertex.
  for (int g = 0; g <= xpbd::Parts; ++g)
  {
    const size_t start = this->FemGroups[g];
    const size_t end = g < xpbd::Parts ? this->FemGroups[g + 1] : this->HotFems.size();
    if (this->FemBatched[g] % xpbd::FemLanes != 0 || start + this->FemBatched[g] > end)
    {
      return fail("FEM batches of group " + std::to_string(g) + " do not fit it");
    }
    for (size_t b = 0; b < this->FemBatched[g] / xpbd::FemLanes; ++b)
    {
      xpbd::FemBatchRest packed{};
      xpbd::PackFemBatch(this->HotFems.data() + start + b * xpbd::FemLanes, packed);
      const size_t at = this->FemRestBase[g] + b;
      if (at >= this->FemRest.size() || !xpbd::SameFemBatch(this->FemRest[at], packed))
      {
        return fail("FEM batch " + std::to_string(b) + " of group " + std::to_string(g) +
          ": its packed rest data differs from its entries");
      }
    }
    for (size_t h = start; h < start + this->FemBatched[g]; ++h)
    {
      const xpbd::FemTet& t = this->HotFems[h];
      if (t.V[0] >= 0 && !this->FitsFem(h, t.V))
      {
        return fail("FEM tet " + std::to_string(h) + " shares a vertex with its batch");
      }
    }
  }
  return check(
           "edge", this->EdgeGroups, this->HotEdges.size(), this->HotEdgeOf, this->EdgeHot,
           [&](size_t h) { return &this->HotEdges[h].I; }, 2) &&
    check(
      "tet", this->TetGroups, this->HotTets.size(), this->HotTetOf, this->TetHot,
      [&](size_t h) { return this->HotTets[h].V; }, 4) &&
    check(
      "triangle", this->TriGroups, this->HotTris.size(), this->HotTriOf, this->TriHot,
      [&](size_t h) { return this->HotTris[h].V; }, 3) &&
    check(
      "FEM tet", this->FemGroups, this->HotFems.size(), this->HotFemOf, this->TetFem,
      [&](size_t h) { return this->HotFems[h].V; }, 4);
}

bool TetModel::FitsPart(std::size_t h, const xpbd::Groups& g, const std::int32_t* v, int k) const
{
  const int group = xpbd::GroupOf(g, h);
  if (group == xpbd::Parts)
  {
    return true;
  }
  for (int j = 0; j < k; ++j)
  {
    if (v[j] < 0 || static_cast<size_t>(v[j]) >= this->VertexPart.size() ||
      this->VertexPart[v[j]] != group)
    {
      return false;
    }
  }
  return true;
}

bool TetModel::FitsFem(std::size_t h, const std::int32_t* v) const
{
  if (!this->FitsPart(h, this->FemGroups, v, 4))
  {
    return false;
  }
  const int g = xpbd::GroupOf(this->FemGroups, h);
  const size_t start = this->FemGroups[g];
  return h >= start + this->FemBatched[g] || xpbd::FitsFemBatch(this->HotFems.data(), start, h, v);
}

void TetModel::ScheduleXPBD()
{
  const size_t n = this->X.size();
  // Weight of a vertex: the constraints on it (an edge, a tet and a triangle
  // cost about the same per vertex they move).
  std::vector<double> weight(n, 0.0);
  std::vector<std::uint8_t> eligible(n, 0);
  for (const Body& b : this->Bodies)
  {
    std::fill(eligible.begin() + b.Offset, eligible.begin() + b.Offset + b.NumberOfPoints, 1);
  }
  // The packed ids are slots: weigh their vertices.
  auto vertex = [&](std::int32_t s) { return this->SlotVertex[s]; };
  for (const HotEdge& e : this->HotEdges)
  {
    weight[vertex(e.I)] += 1;
    weight[vertex(e.J)] += 1;
  }
  for (const HotTet& t : this->HotTets)
  {
    for (std::int32_t v : t.V)
    {
      weight[vertex(v)] += 1;
    }
  }
  for (const HotTri& t : this->HotTris)
  {
    for (std::int32_t v : t.V)
    {
      weight[vertex(v)] += 1;
    }
  }
  for (const HotFem& t : this->HotFems)
  {
    for (std::int32_t v : t.V)
    {
      weight[vertex(v)] += 4; // an FEM tet costs about four Teschner constraints
    }
  }
  std::vector<std::int8_t> part;
  xpbd::PartitionVertices(this->X0.data(), n, weight, eligible, part);
  // New slots, part by part (each in vertex order), and the packed ids on them.
  std::vector<std::int32_t> slot(n, -1), slotVertex;
  slotVertex.reserve(n);
  for (int p : { 0, 1, -1 })
  {
    for (size_t v = 0; v < n; ++v)
    {
      if (part[v] == p)
      {
        slot[v] = static_cast<std::int32_t>(slotVertex.size());
        slotVertex.push_back(static_cast<std::int32_t>(v));
      }
    }
  }
  auto renumber = [&](std::int32_t* ids, int k)
  {
    if (ids[0] >= 0)
    {
      for (int j = 0; j < k; ++j)
      {
        ids[j] = slot[this->SlotVertex[ids[j]]];
      }
    }
  };
  for (HotEdge& e : this->HotEdges)
  {
    renumber(&e.I, 2);
  }
  for (HotTet& t : this->HotTets)
  {
    renumber(t.V, 4);
  }
  for (HotTri& t : this->HotTris)
  {
    renumber(t.V, 3);
  }
  for (HotFem& t : this->HotFems)
  {
    renumber(t.V, 4);
  }
  this->Slot.swap(slot);
  this->SlotVertex.swap(slotVertex);
  this->VertexPart.assign(n, -1);
  for (size_t v = 0; v < n; ++v)
  {
    this->VertexPart[this->Slot[v]] = part[v];
  }
  std::vector<std::int32_t> ids, order;
  ids.clear();
  for (const HotEdge& e : this->HotEdges)
  {
    ids.push_back(e.I);
    ids.push_back(e.J);
  }
  xpbd::Schedule(ids, 2, this->VertexPart, order, this->EdgeGroups);
  Permute(this->HotEdges, this->HotEdgeOf, this->EdgeHot, order);
  ids.clear();
  for (const HotTet& t : this->HotTets)
  {
    ids.insert(ids.end(), t.V, t.V + 4);
  }
  xpbd::Schedule(ids, 4, this->VertexPart, order, this->TetGroups);
  Permute(this->HotTets, this->HotTetOf, this->TetHot, order);
  ids.clear();
  for (const HotTri& t : this->HotTris)
  {
    ids.insert(ids.end(), t.V, t.V + 3);
  }
  xpbd::Schedule(ids, 3, this->VertexPart, order, this->TriGroups);
  Permute(this->HotTris, this->HotTriOf, this->TriHot, order);
  ids.clear();
  for (const HotFem& t : this->HotFems)
  {
    ids.insert(ids.end(), t.V, t.V + 4);
  }
  xpbd::Schedule(ids, 4, this->VertexPart, order, this->FemGroups);
  for (int g = 0; g <= xpbd::Parts; ++g)
  {
    const size_t end = g < xpbd::Parts ? this->FemGroups[g + 1] : order.size();
    this->FemBatched[g] = xpbd::BatchFemTets(ids, order, this->FemGroups[g], end);
  }
  Permute(this->HotFems, this->HotFemOf, this->TetFem, order);
  this->PackFemRest();
  this->FemTailLeft = 0;
  this->UpdateLiveRanges();
  this->EdgeStepH = 0; // the edge factors follow the new order at the next step
}

void TetModel::BatchFemTail()
{
  const int g = xpbd::Parts;
  const size_t start = this->FemGroups[g] + this->FemBatched[g];
  const size_t end = this->HotFems.size();
  if (end < start + std::max(FemTailBatchAt, 2 * this->FemTailLeft))
  {
    return;
  }
  // The tail's live entries (holes dropped) in batch order.
  std::vector<std::int32_t> ids, order;
  for (size_t h = start; h < end; ++h)
  {
    ids.insert(ids.end(), this->HotFems[h].V, this->HotFems[h].V + 4);
    if (this->HotFems[h].V[0] >= 0)
    {
      order.push_back(static_cast<std::int32_t>(h - start));
    }
  }
  const size_t batched = xpbd::BatchFemTets(ids, order, 0, order.size());
  Permute(this->HotFems, this->HotFemOf, this->TetFem, order, start);
  // The new batches' packed rest data, after the group's others.
  const size_t first = this->FemBatched[g] / xpbd::FemLanes;
  this->FemBatched[g] += batched;
  this->FemRest.resize(this->FemRestBase[g] + this->FemBatched[g] / xpbd::FemLanes);
  for (size_t b = first; b < this->FemBatched[g] / xpbd::FemLanes; ++b)
  {
    xpbd::PackFemBatch(this->HotFems.data() + this->FemGroups[g] + b * xpbd::FemLanes,
      this->FemRest[this->FemRestBase[g] + b]);
  }
  this->FemTailLeft = order.size() - batched;
}

void TetModel::UpdateLiveRanges()
{
  const size_t n = this->X.size();
  this->LiveVertices.clear();
  this->LiveSlots.clear();
  this->LiveFor = n;
  // The bodies tile the vertices, each its points then its reserve
  // (AddBody appends, ReserveBodyPoints grows the body added last).
  std::vector<std::pair<size_t, size_t>> skipSlots;
  for (const Body& body : this->Bodies)
  {
    const auto begin = static_cast<size_t>(body.Offset);
    const size_t live = begin + static_cast<size_t>(body.NumberOfPoints);
    const size_t end = live + static_cast<size_t>(body.Reserve);
    this->LiveVertices.push_back(LiveRange{ begin, live });
    // The reserve's slots, when they are one run of serial slots: the serial
    // slots number their vertices in order, so a run as long as the reserve
    // from its first vertex's slot to its last's holds exactly the reserve.
    if (end > live && this->Slot.size() == n && this->VertexPart.size() == n)
    {
      const auto s0 = static_cast<size_t>(this->Slot[live]);
      const auto s1 = static_cast<size_t>(this->Slot[end - 1]);
      if (s1 >= s0 && s1 - s0 == end - 1 - live && this->VertexPart[s0] < 0)
      {
        skipSlots.emplace_back(s0, s1 + 1);
      }
    }
  }
  // (Ascending: serial slots follow the vertices, and so do the bodies.)
  size_t s = 0;
  for (const auto& [s0, s1] : skipSlots)
  {
    if (s0 > s)
    {
      this->LiveSlots.push_back(LiveRange{ s, s0 });
    }
    s = s1;
  }
  if (this->SlotVertex.size() > s)
  {
    this->LiveSlots.push_back(LiveRange{ s, this->SlotVertex.size() });
  }
}

void TetModel::PackFemRest()
{
  size_t batches = 0;
  for (int g = 0; g <= xpbd::Parts; ++g)
  {
    this->FemRestBase[g] = batches;
    batches += this->FemBatched[g] / xpbd::FemLanes;
  }
  this->FemRest.resize(batches);
  for (int g = 0; g <= xpbd::Parts; ++g)
  {
    for (size_t b = 0; b < this->FemBatched[g] / xpbd::FemLanes; ++b)
    {
      xpbd::PackFemBatch(this->HotFems.data() + this->FemGroups[g] + b * xpbd::FemLanes,
        this->FemRest[this->FemRestBase[g] + b]);
    }
  }
}
} // namespace hss::deform
