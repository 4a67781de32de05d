#pragma once
// The files users hand to mmrel (scenarios, correlation matrices, checkpoints), read defensively: only
// a regular file or a character device, checked before it is opened, so that a FIFO cannot block; a
// size limit, so that /dev/zero or a wrong path cannot eat the memory; and a structural check of JSON
// text before it is parsed, so that a duplicate key never silently replaces its first value and a
// nesting thousands deep is refused before anything recurses over it. And the files mmrel writes:
// only a regular file, never one of the run's inputs.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace mmrel {

inline constexpr std::size_t kMaxInputFileBytes = std::size_t{64} << 20;  ///< 64 MiB
inline constexpr int kMaxJsonDepth = 64;  ///< far beyond any scenario (about 6 levels)

/// The whole file. Throws InputError naming the path if it does not exist, is neither a regular file
/// nor a character device (a FIFO, a socket, a directory: refused before it is opened), cannot be
/// opened or holds more than max_bytes.
std::string readInputFile(const std::string& path, std::size_t max_bytes = kMaxInputFileBytes);

/// Checks a path mmrel is about to write (what: the option that names it, "--json"): it does not exist
/// yet and its directory exists and is writable, or it is a regular file (not a symbolic link, a device, a
/// FIFO or a directory, which writing or renaming over would replace or block on), and it is not the same
/// file as any of `inputs` (the run's own input files; those that do not exist are skipped). Throws
/// InputError naming the option, the path and the reason.
void checkOutputPath(const std::string& what, const std::string& path,
                     std::span<const std::string> inputs = {});

/// Throws InputError ("source: /robots/a/delta: duplicate key", "source: /x/0/...: nested deeper than
/// 64 levels") for a duplicate object key or nesting deeper than kMaxJsonDepth. Malformed text is left
/// to the parser, whose message says where it broke.
void checkJsonStructure(std::string_view text, const std::string& source);

/// An m x m matrix from JSON text, an array of m rows of m numbers (the `mmrel bounds --rho-matrix`
/// file). Throws InputError naming `source` and the row or entry for malformed text, a wrong shape or
/// an entry that is not a number. Whether it is a correlation matrix is validateCorrelationMatrix's.
Eigen::MatrixXd parseMatrixJson(std::string_view text, const std::string& source, std::size_t m);

}  // namespace mmrel
