# The reports and figures (src/reports).
formtune_add_test(reports_test SOURCES reproduce_report_test.cpp plot_test.cpp simulate_report_test.cpp
  report_directory_test.cpp LIBS formtune::reports)
# The tuning and identification reports (`tune --report`, `identify --report`),
# built with their parts only (FORMTUNE_SKIP_PARTS).
if(TARGET formtune::tuning_formats)
  formtune_add_test(tuning_report_test SOURCES tuning_report_test.cpp LIBS formtune::reports)
endif()
if(TARGET formtune::identification_formats)
  formtune_add_test(identification_report_test SOURCES identification_report_test.cpp
    LIBS formtune::reports)
endif()
