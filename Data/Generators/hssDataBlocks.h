// Synthetic tetrahedral blocks: a box of nx x ny x nz vertices whose
// hexahedral cells are each split into 5 or 6 positively oriented tets, and
// the flat, overlapping layouts of such blocks used by the collision scenes.
//
// Usage:
//   hss::data::BlockSpec spec;            // 4x4x4 vertices, 1 cm edge, 6 tets a cell
//   auto cube = hss::data::MakeTetBlock(spec);   // 64 points, 162 tets
//   hss::data::LayoutSpec layout;         // 10x10 blocks, spacing 0.8 x size
//   auto cube7 = hss::data::MakeLayoutBlock(spec, layout, 7); // block 7 of 100
//
// The 6-tet split is the Freudenthal (Kuhn) split around each cell's main
// diagonal (vertex (0,0,0) to (1,1,1)); all cells use the same diagonal
// direction, so neighbouring cells share their face diagonals (conforming).
// The 5-tet split puts the central tet on the 4 cell vertices of even global
// parity (i + j + k even), which makes it conforming as well.
#ifndef hssDataBlocks_h
#define hssDataBlocks_h

#include "vtkSmartPointer.h"

class vtkUnstructuredGrid;

namespace hss::data
{
struct BlockSpec
{
  int Vertices[3] = { 4, 4, 4 };         ///< vertices along x, y, z (>= 2 each)
  double Size[3] = { 0.01, 0.01, 0.01 }; ///< edge lengths of the block (m)
  int TetsPerCell = 6;                   ///< 5 or 6
};

/// A block with its minimum corner at the origin; points x fastest, then y, z.
/// Returns nullptr for an invalid spec.
vtkSmartPointer<vtkUnstructuredGrid> MakeTetBlock(const BlockSpec& spec);

/// Rotates the points about the block's centre (angles in degrees about x, then
/// y, then z) and then translates them.
void MoveRigidly(vtkUnstructuredGrid* grid, const double centre[3], const double anglesDeg[3],
  const double translation[3]);

/// p -> r (p - centre) + centre + translation for every point.
void TransformPoints(vtkUnstructuredGrid* grid, const double centre[3], const double r[3][3],
  const double translation[3]);

struct LayoutSpec
{
  int Count[3] = { 10, 10, 1 }; ///< blocks along x, y, z
  /// Distance between neighbouring block origins as a fraction of the block
  /// size; < 1 makes neighbours overlap.
  double Spacing = 0.8;
  /// Amplitude of the deterministic per-block rotation (degrees) and of the
  /// offset along each axis (fraction of the block size), so that vertices
  /// do not lie exactly on their neighbours' faces.
  double JitterAngleDeg = 3.0;
  double JitterOffset = 0.02;
};

/// Number of blocks of a layout.
int LayoutSize(const LayoutSpec& layout);

/// Block `index` of a layout (index = x fastest, then y, then z), moved to
/// its place; nullptr for an invalid spec or index.
vtkSmartPointer<vtkUnstructuredGrid> MakeLayoutBlock(
  const BlockSpec& block, const LayoutSpec& layout, int index);
}

#endif
