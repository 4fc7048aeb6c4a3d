// Compile cost: including every module and calling nothing. The checks are compile-time facts that
// hold only if the umbrella really brings in every module.
#include <ctrlkit/ctrlkit.hpp>

static_assert(ctrlkit::dynamic == Eigen::Dynamic);
static_assert(ctrlkit::models::Biped5::dof == 5);
static_assert(ctrlkit::control::max_reference_order >= 2);

int main() { return ctrlkit::identification::SubspaceOptions{}.block_rows > 0 ? 0 : 1; }
