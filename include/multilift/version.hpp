#pragma once
// Kept equal to project(multilift VERSION …) in CMakeLists.txt; a test checks it.
namespace multilift {
inline constexpr const char* version = "0.1.0";
}  // namespace multilift
