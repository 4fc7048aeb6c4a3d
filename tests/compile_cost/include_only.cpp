// Compile cost: including every module and calling nothing. The checks are compile-time facts that
// hold only if the umbrella really brings in every module.
#include <type_traits>

#include <ctrlkit/ctrlkit.hpp>

#include "expect.hpp"

static_assert(ctrlkit::dynamic == Eigen::Dynamic);
static_assert(ctrlkit::models::Biped5::dof == 5);
static_assert(ctrlkit::control::max_reference_order >= 2);
static_assert(std::is_class_v<ctrlkit::optimization::QpSolver>);
static_assert(std::is_class_v<ctrlkit::io::Table>);
static_assert(std::is_class_v<ctrlkit::identification::pde::FieldData>);
static_assert(std::is_class_v<ctrlkit::lti::ZohDiscretization>);
static_assert(std::is_class_v<ctrlkit::control::LinearMpc>);
static_assert(std::is_class_v<ctrlkit::identification::sindy::ControlAffineSindy<2, 1, 1>>);

int main() {
  // The static_asserts above are the compile-time checks; at run time, one default of the umbrella.
  const double rows = double(ctrlkit::identification::subspace::SubspaceOptions{}.block_rows);
  return rows > 0 ? 0
                  : compile_cost::assert_fail("include_only", "SubspaceOptions::block_rows is not positive");
}
