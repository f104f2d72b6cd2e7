#pragma once
// The seed paper's measuring positions A, B and C: the local packing density is read at 5, 14
// and 23 mm above the floor of its container (Section 4.1, Table 1, Fig. 10). Written once here;
// the DEM measurement (sim/measure), the scene default and the twin's scaled positions use it.
#include <array>

namespace rigtwin::model {

/// Heights of A, B, C above the container floor (m).
inline constexpr std::array<double, 3> cPaperPositionHeights_m{5e-3, 14e-3, 23e-3};

}  // namespace rigtwin::model
