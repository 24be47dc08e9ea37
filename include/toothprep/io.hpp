#pragma once
/// \file
/// Umbrella header of the io module: STL, PLY and OBJ readers and writers, and `read_mesh` /
/// `write_mesh` by file extension.

#include "toothprep/io/obj.hpp"
#include "toothprep/io/ply.hpp"
#include "toothprep/io/read_mesh.hpp"
#include "toothprep/io/stl.hpp"
