// The line test every part of the observation uses (../shared/docs/reference-setting.md,
// "Viewpoint graph"): the published 4-connected Bresenham walk from `a` to `b`.
#ifndef ARIADNE_LINE_OF_SIGHT_H_
#define ARIADNE_LINE_OF_SIGHT_H_

#include "ariadne/geometry.h"
#include "ariadne/grid_view.h"

namespace ariadne {

// True when no occupied or unknown cell lies on the walk from `a` to `b`
// (`b`'s own cell excluded, `a`'s included). Cells outside `grid` end the walk.
bool LineOfSightClear(const GridView& grid, Point a, Point b);

}  // namespace ariadne

#endif  // ARIADNE_LINE_OF_SIGHT_H_
