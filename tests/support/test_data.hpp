#pragma once
// Where the tests find tests/data. Every test file is compiled with
// TOOTHPREP_TEST_DATA=toothprep_test_data_dir() and this header force-included, so no test file's
// compile line holds the checkout's path (ccache then hits across checkouts); the path is compiled
// into support/test_data.cpp alone.

/// The absolute path of tests/data in the source tree.
const char* toothprep_test_data_dir();
