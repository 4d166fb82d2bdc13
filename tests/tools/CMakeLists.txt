# tools/plot_results.py plots synthetic runs in a temporary folder and checks that every PNG
# (Figures 8, 9, 12, the success table) and markdown file was written, is not empty, and that
# bad input gives errors naming the file. Skipped (exit 77) where /usr/bin/python3 lacks
# numpy or matplotlib (Debian: apt-get install python3-matplotlib).
add_test(NAME tools/plot_results
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/plot_results.py --selftest)
set_tests_properties(tools/plot_results PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
