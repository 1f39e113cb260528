// What `pmlab compare` scores (error_metrics.h): an estimate against a
// reference, as two CSV files matched row by row or two PFM images matched
// pixel by pixel.
#pragma once

#include <string>
#include <vector>

#include "accuracy/error_metrics.h"

namespace pmlab {

// An estimate CSV (photon/estimate_file.h) and a reference CSV
// (reference_file.h), read together and matched by position: the same row
// count and, row by row, the same point (within 1e-6 of the coordinates'
// scale: a reformatted number is the same point), the same face and, when
// both files have normals, the same side. Region from the reference's
// `region` column, else the estimate's, else none. InputError naming the
// file and line for what either reader refuses, a row without a match, a
// point that differs, and for no rows.
std::vector<ErrorPoint> compare_csv_files(const std::string& estimate,
                                          const std::string& reference);

// Two PFM images (base/image.h) of the same size, pixel by pixel: the
// reference exact (se 0), no regions. InputError for unreadable images,
// sizes that differ and a reference pixel that is not finite.
std::vector<ErrorPoint> compare_pfm_images(const std::string& estimate,
                                           const std::string& reference);

}  // namespace pmlab
