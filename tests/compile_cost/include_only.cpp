// Compile cost: including every module and calling nothing. The checks are compile-time facts that
// hold only if the umbrella really brings in every module.
#include <type_traits>

#include <ctrlkit/ctrlkit.hpp>

static_assert(ctrlkit::dynamic == Eigen::Dynamic);
static_assert(ctrlkit::models::Biped5::dof == 5);
static_assert(ctrlkit::control::max_reference_order >= 2);
static_assert(std::is_class_v<ctrlkit::optimization::QpSolver>);
static_assert(std::is_class_v<ctrlkit::io::Table>);
static_assert(std::is_class_v<ctrlkit::identification::pde::FieldData>);
static_assert(std::is_class_v<ctrlkit::lti::ZohDiscretization>);
static_assert(std::is_class_v<ctrlkit::control::LinearMpc>);
static_assert(std::is_class_v<ctrlkit::identification::sindy::ControlAffineSindy<2, 1, 1>>);

int main() { return ctrlkit::identification::SubspaceOptions{}.block_rows > 0 ? 0 : 1; }
