#pragma once
// 3D DDA voxel traversal (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for Ray
// Tracing", Eurographics 1987) over the grid's integer keys.
//
// traverse(start, end, inv_r, visit) calls visit(key) for every voxel the segment
// start -> end passes through, in order, starting with the voxel of `start` and ending
// with the voxel of `end` (both included). Where the segment crosses an edge or corner
// exactly (ties in the crossing parameter) it steps one axis at a time, x before y before z,
// so the visited voxels are always face-connected. visit returns false to stop early.
// traverse returns true when it reached the end voxel.
//
// Precondition: start and end are finite and lie within +-2^30 voxels of the origin, so the
// keys fit in int32 (asserted). Callers with unbounded input clip the segment first, as
// depth integration does with the map extent. A zero-length segment visits one voxel.

#include "vsep/kernels/detail/dda_impl.hpp"
