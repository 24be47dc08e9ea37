#include "support/test_data.hpp"

const char* toothprep_test_data_dir() { return TOOTHPREP_TEST_DATA_DIR; }
