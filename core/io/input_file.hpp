#pragma once
// Reading the files users hand to mmrel (scenarios, correlation matrices) defensively: a size limit, so
// that /dev/zero or a wrong path cannot eat the memory, and a structural check of JSON text before it
// is parsed, so that a duplicate key never silently replaces its first value and a nesting thousands
// deep is refused before anything recurses over it.
#include <cstddef>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace mmrel {

inline constexpr std::size_t kMaxInputFileBytes = std::size_t{64} << 20;  ///< 64 MiB
inline constexpr int kMaxJsonDepth = 64;  ///< far beyond any scenario (about 6 levels)

/// The whole file. Throws InputError naming the path if it cannot be opened or holds more than
/// max_bytes.
std::string readInputFile(const std::string& path, std::size_t max_bytes = kMaxInputFileBytes);

/// Throws InputError ("source: /robots/a/delta: duplicate key", "source: /x/0/...: nested deeper than
/// 64 levels") for a duplicate object key or nesting deeper than kMaxJsonDepth. Malformed text is left
/// to the parser, whose message says where it broke.
void checkJsonStructure(std::string_view text, const std::string& source);

/// An m x m matrix from JSON text, an array of m rows of m numbers (the `mmrel bounds --rho-matrix`
/// file). Throws InputError naming `source` and the row or entry for malformed text, a wrong shape or
/// an entry that is not a number. Whether it is a correlation matrix is validateCorrelationMatrix's.
Eigen::MatrixXd parseMatrixJson(std::string_view text, const std::string& source, std::size_t m);

}  // namespace mmrel
