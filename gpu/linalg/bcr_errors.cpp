#include "gpu/linalg/bcr_errors.hpp"

#include <limits>
#include <sstream>

#include "core/linalg/block_cyclic_reduction.hpp"

namespace trajopt::gpu::detail {

void throw_singular_block(int level, long block, long block_size, bool non_finite) {
  std::ostringstream msg;
  msg << "DeviceBcr::factorize: diagonal block " << block << " of level " << level << " (input block "
      << (block << level) << ", B = " << block_size << ") "
      << (non_finite ? "has non-finite entries in its LU factors" : "is exactly singular (zero pivot)");
  if (level > 0) {
    msg << ". It is a Schur complement formed by the reduction: an indefinite matrix can be nonsingular and"
           " still break down in this fixed block order";
  }
  const double rcond = non_finite ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  throw SingularBlockError(msg.str(), level, block, block << level, rcond);
}

}  // namespace trajopt::gpu::detail
