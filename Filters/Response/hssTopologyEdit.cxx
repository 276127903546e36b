#include "hssTopologyEdit.h"

#include <algorithm>

namespace hss::response
{
Triangle OrganTopology::Key(const Triangle& t)
{
  Triangle k = t;
  std::sort(k.begin(), k.end());
  return k;
}

OrganTopology::Changes OrganTopology::Take(Dirty& d)
{
  Changes c;
  c.Whole = d.Whole;
  if (!c.Whole)
  {
    std::sort(d.Indices.begin(), d.Indices.end());
    d.Indices.erase(std::unique(d.Indices.begin(), d.Indices.end()), d.Indices.end());
    c.Indices.swap(d.Indices);
  }
  d.Whole = false;
  d.Indices.clear();
  return c;
}

void OrganTopology::Mark(Dirty& d, std::int64_t index, std::int64_t size)
{
  // A consumer that does not take its changes costs no more than a rewrite:
  // past the list's size the record becomes "everything".
  if (d.Whole)
  {
    return;
  }
  if (static_cast<std::int64_t>(d.Indices.size()) > size + 64)
  {
    d.Whole = true;
    d.Indices.clear();
    return;
  }
  d.Indices.push_back(index);
}

void OrganTopology::Insert(const Triangle& t, int list)
{
  auto& l = this->S[list];
  const auto at = static_cast<std::int64_t>(l.size());
  l.push_back(t);
  this->Index[Key(t)] = Where{ list, at };
  this->Mark(this->SurfaceDirty[list], at, at + 1);
}

bool OrganTopology::Erase(const Triangle& key, Triangle* was)
{
  auto it = this->Index.find(key);
  if (it == this->Index.end())
  {
    return false;
  }
  const Where w = it->second;
  auto& l = this->S[w.List];
  if (was)
  {
    *was = l[w.Index];
  }
  this->Index.erase(it);
  const auto last = static_cast<std::int64_t>(l.size()) - 1;
  if (w.Index != last)
  {
    l[w.Index] = l[last];
    this->Index[Key(l[w.Index])].Index = w.Index;
    this->Mark(this->SurfaceDirty[w.List], w.Index, last);
  }
  l.pop_back();
  return true;
}

bool OrganTopology::Apply(const TopologyEdit& e, std::string* why)
{
  auto fail = [&](const std::string& m)
  {
    if (why)
    {
      *why = m;
    }
    return false;
  };
  const auto nt = e.NumberOfTets;
  if (nt < 0 || e.NumberOfPoints < 0 || e.Flags.size() != e.FlagFaces.size() ||
    e.Tets.size() != 4 * (e.Reset ? static_cast<size_t>(nt) : e.Slots.size()))
  {
    return fail("a topology edit whose arrays disagree in size");
  }
  if (!e.Reset && e.Version != this->V + 1)
  {
    return fail("a topology edit of version " + std::to_string(e.Version) +
      " cannot follow version " + std::to_string(this->V) + " (one was missed)");
  }
  for (std::int64_t s : e.Slots)
  {
    if (s < 0 || s >= nt)
    {
      return fail(
        "a topology edit writes tet slot " + std::to_string(s) + " of " + std::to_string(nt));
    }
  }
  for (std::int64_t id : e.Tets)
  {
    if (id < 0 || id >= e.NumberOfPoints)
    {
      return fail("a topology edit names point " + std::to_string(id) + " of " +
        std::to_string(e.NumberOfPoints));
    }
  }
  if (e.Reset)
  {
    this->T = e.Tets;
    this->S[Outer].clear();
    this->S[Cut].clear();
    this->Index.clear();
    this->Index.reserve(e.SurfaceAdded.size());
    this->TetDirty = Dirty{};
    this->SurfaceDirty[Outer] = Dirty{};
    this->SurfaceDirty[Cut] = Dirty{};
  }
  else
  {
    const auto before = static_cast<std::int64_t>(this->T.size() / 4);
    this->T.resize(4 * static_cast<size_t>(nt));
    for (size_t k = 0; k < e.Slots.size(); ++k)
    {
      std::copy(
        e.Tets.begin() + 4 * k, e.Tets.begin() + 4 * k + 4, this->T.begin() + 4 * e.Slots[k]);
      this->Mark(this->TetDirty, e.Slots[k], nt);
    }
    for (std::int64_t s = before; s < nt; ++s)
    {
      this->Mark(this->TetDirty, s, nt); // new slots the edit did not list stay as they were
    }
    for (const Triangle& t : e.SurfaceRemoved)
    {
      this->Erase(Key(t));
    }
  }
  for (const Triangle& t : e.SurfaceAdded)
  {
    this->Erase(Key(t)); // re-added with another orientation
    this->Insert(t, Outer);
  }
  for (size_t k = 0; k < e.FlagFaces.size(); ++k)
  {
    const Triangle key = Key(e.FlagFaces[k]);
    auto it = this->Index.find(key);
    const int want = e.Flags[k] ? Cut : Outer;
    if (it != this->Index.end() && it->second.List != want)
    {
      Triangle t;
      this->Erase(key, &t);
      this->Insert(t, want);
    }
  }
  this->V = e.Version;
  this->Points = e.NumberOfPoints;
  return true;
}
} // namespace hss::response
