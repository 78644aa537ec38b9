//! Geometry of machine parts: mesh building from simple solids, mesh import (STL, OBJ; units;
//! welding) and sphere–mesh contact through parry's `TriMesh` and its BVH, with
//! face/edge/vertex de-duplication.

pub mod mesh_builder;
pub mod mesh_contact;
pub mod mesh_import;

pub use mesh_contact::{Feature, MeshContact, MeshSurface, Side};
pub use mesh_import::{load_mesh, mesh_from_triangles, ImportedMesh, MeshError, TriangleMesh};
