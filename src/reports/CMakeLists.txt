# The report layer of docs/architecture.md: Markdown reports, human tables and
# gnuplot figures (data, script, SVG, PNG), above the file formats. Only the
# program links it; it is not installed.
add_library(formtune_reports
  plot.cpp
  report_directory.cpp
  simulation_table.cpp
  reproduce_report.cpp
  simulate_report.cpp
)
add_library(formtune::reports ALIAS formtune_reports)
target_link_libraries(formtune_reports PUBLIC formtune::formats)
if(TARGET formtune_tuning_formats)
  target_sources(formtune_reports PRIVATE tuning_report.cpp sweep_report.cpp)
  target_link_libraries(formtune_reports PUBLIC formtune::tuning_formats)
endif()
if(TARGET formtune_identification_formats)
  target_sources(formtune_reports PRIVATE identification_report.cpp identification_figures.cpp)
  target_link_libraries(formtune_reports PUBLIC formtune::identification_formats)
endif()
