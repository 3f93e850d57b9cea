# The reports and figures (src/reports).
formtune_add_test(reports_test SOURCES reproduce_report_test.cpp plot_test.cpp simulate_report_test.cpp
  LIBS formtune::reports)
