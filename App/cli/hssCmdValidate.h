// What hss validate writes for one case of the FEM validation
// (hssFemValidation.h), shared with hss bench response's validation section.
#ifndef hssCmdValidate_h
#define hssCmdValidate_h

#include "hssFemValidation.h"

#include <vtk_jsoncpp.h>

namespace hss::cli
{
/// case, model, youngs_modulus_pa, poisson_ratio, law, tolerance_rel, pass,
/// meshes (coarse to fine: tets, cost_ms, error_rel, resolution, measured,
/// expected, newton_iterations, cg_iterations, converged) and, for the Hertz
/// case, radius_m and the finest mesh's samples (depth_m, force_N).
Json::Value ValidationCaseJson(const hss::deform::validation::CaseResult& c);
} // namespace hss::cli

#endif
