// A speaker adaptation (MLLR) transform as SphinxTrain's mllr_solve writes it, checked before
// PocketSphinx reads it: its reader trusts the counts in the file and the transform is applied
// over the model's own feature streams, so a short or mis-shaped file would read past its arrays.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "base/result.hpp"

namespace roboclean::speech {

/// Checks @p text (the file @p path's bytes) is one class of MLLR transform for feature streams
/// of the sizes in @p stream_sizes: per stream its size, then the matrix A (size rows of size
/// numbers), the offset b and the variance scale h (size numbers each), all finite. Errors name
/// path:line.
Result<void> check_mllr(std::string_view text, const std::string& path,
                        const std::vector<int>& stream_sizes);

/// The stream sizes of a PocketSphinx -svspec ("0-12/13-25/26-38" is 13, 13, 13); empty @p
/// svspec: one stream of @p feature_size.
Result<std::vector<int>> stream_sizes_of(std::string_view svspec, int feature_size);

}  // namespace roboclean::speech
