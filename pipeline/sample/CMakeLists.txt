# chuteflow::sample — the time analysis behind the `sample` stage: steady state, averaged
# profiles, bulk region and averages with block error bars, momentum balance, spectra (FFTW),
# and the profile-frame codec. A library of its own: it needs the engine's frames and FFTW, not
# the catalog or the stages, so its tests (and the accuracy study) link it without them.
add_library(chuteflow_sample STATIC
  analyze.cpp
  bulk.cpp
  derivative.cpp
  json_numbers.cpp
  profile_codec.cpp
  profiles.cpp
  real_fft.cpp
  sample_config.cpp
  sample_result.cpp
  spectrum.cpp
  statistics.cpp
  steady_state.cpp
  time_series.cpp
)
add_library(chuteflow::sample ALIAS chuteflow_sample)
target_link_libraries(chuteflow_sample
  PUBLIC chuteflow::options chuteflow::dem Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::FFTW3 ZLIB::ZLIB)
