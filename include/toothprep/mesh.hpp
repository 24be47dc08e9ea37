#pragma once
/// \file
/// Umbrella header of the mesh module.

#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
