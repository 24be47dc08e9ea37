#pragma once
/// \file
/// Umbrella header of the mesh module.

#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/components.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/mesh/validate.hpp"
#include "toothprep/mesh/weld.hpp"
