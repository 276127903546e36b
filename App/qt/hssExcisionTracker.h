// The excision task's score during a session: the rest state taken from the
// simulation before its thread runs, per frame the instrument's motion and
// the force on healthy tissue, and on demand the score of the meshes the
// GUI shows (hss::score, Filters/Response/hssExcisionScore.h; the metrics'
// definitions are in docs/training.md). GUI thread only; Qt-free.
#ifndef hssExcisionTracker_h
#define hssExcisionTracker_h

#include "hssExcisionScore.h"

#include <limits>
#include <map>
#include <string>
#include <vector>

namespace hss::response
{
class Simulation;
}

namespace hss::app
{
class SceneController;

class ExcisionTracker
{
public:
  /// Before the physics thread runs: organ 0 is the host (the kidney),
  /// organ 1 the tumour (as SceneController lays them out).
  void Setup(hss::response::Simulation& sim);
  /// A fresh record (the rest state is kept).
  void Reset();
  /// One frame of the scene as shown (GUI thread): the tip's motion (working
  /// on tissue: in contact, or the meshes' topology changed: a cut), the
  /// force on healthy tissue and, when the meshes' topology changed since
  /// the last frame (a cut), the distance from the blade's sweep since then
  /// to the tumour (the margin at the moment of cutting).
  void AddFrame(
    double t, const SceneController& scene, double healthyForce, const std::string& instrument);
  /// The score of the scene as last shown, at session time `time`: the
  /// meshes' current positions (the GUI's view, while the physics runs).
  hss::score::ExcisionScore Score(const SceneController& scene, double time) const;
  /// The score from the simulation itself (no physics thread may run): the
  /// cut, the pieces and the volumes in the tissue's rest positions (where
  /// in the tissue the cut is, whatever the deformation), the lift in the
  /// current ones.
  hss::score::ExcisionScore Score(hss::response::Simulation& sim, double time) const;
  const std::string& Task() const { return this->TaskName; }
  /// The score for people, one item a line.
  static std::string Text(const hss::score::ExcisionScore& s);

private:
  hss::score::ExcisionScore Motion(double time) const;
  void CutTimeMargin(hss::score::ExcisionScore& s) const;
  std::string TaskName = "free";
  std::vector<std::uint8_t> HostFixed;
  std::vector<std::int64_t> Attached;
  /// The scene has a host organ with tets, and a tumour with tets, as loaded
  /// (Setup); without them there is no geometry to score.
  bool HostHasTets = false, TumourHasTets = false;
  glm::dvec3 RestCentroid{ 0.0 };
  std::int64_t TumourPoints = 0;
  double Lift = 0.005, Limit = 1.0, HostVolume = 0;
  bool RemovesVolume = false;
  std::map<std::string, hss::score::MotionTrack> Tracks;
  bool HasBlade = false;
  glm::dvec3 LastTip{ 0.0 };
  glm::dvec3 LastBlade[2] = { glm::dvec3(0.0), glm::dvec3(0.0) }; ///< from the tip, last frame
  bool HaveTip = false;
  std::uint64_t LastVersion[2] = { 0, 0 };
  double CutMargin = std::numeric_limits<double>::infinity(); ///< m, at the moments of cutting
  hss::score::OverLimit Forces;
};
} // namespace hss::app

#endif
