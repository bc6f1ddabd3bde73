# chuteflow::fit — rheology laws, joint Ceres fits, and flows predicted from the laws.
# Depends on no other chuteflow library; dem/units.h (header-only) gives rho_p. Boost.Math
# (header-only, found at the top): TOMS 748 root refinement.

add_library(chuteflow_fit STATIC
  laws.cpp
  rheology.cpp
  roots.cpp
  profiles.cpp
  predict.cpp
  fit_problem.cpp
  fit.cpp
  fit_profiles.cpp
  fit_json.cpp
  out_of_sample.cpp
)
add_library(chuteflow::fit ALIAS chuteflow_fit)
target_link_libraries(chuteflow_fit
  PUBLIC chuteflow::options chuteflow::core Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE Boost::headers)
