// Smoke test: assimp 5.2 links and imports STL and OBJ meshes.
//
// The test writes two tiny files into a fresh temporary directory, imports them with
// triangulation and joined identical vertices (the import Quell uses), checks counts,
// bounding boxes and enclosed volumes against hand values, and removes the directory.
// Neither format carries a unit; the coordinates below are written in mm, as CAD exports
// usually are, and compared in mm.
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

namespace {

namespace fs = std::filesystem;

// Triangulate | JoinIdenticalVertices alone does NOT join an STL's corners: the STL reader gives
// every corner its facet's normal and joining compares normals too, so a tetrahedron keeps 12
// vertices. Dropping the normals first (aiProcess_DropNormals runs before joining) leaves the
// 4 shared points. Quell's geometry needs positions only; normals can be recomputed.
constexpr unsigned int kImportFlags =
    aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_DropNormals;

// After triangulation assimp 5.2 sets aiPrimitiveType_NGONEncodingFlag (0x10) next to
// aiPrimitiveType_TRIANGLE on meshes that had polygons, so compare without that bit.
unsigned int primitive_types(const aiMesh& mesh) {
  return mesh.mPrimitiveTypes & ~static_cast<unsigned int>(aiPrimitiveType_NGONEncodingFlag);
}

// A directory made with mkdtemp (unique, mode 0700) and removed, with its files, on scope exit.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "quell_smoke_assimp_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp(" + pattern + "): " + std::strerror(errno));
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  ASSERT_TRUE(out) << "could not write " << path;
}

// Enclosed volume of a closed triangle mesh with outward faces (divergence theorem):
// sum over faces of a . (b x c) / 6. Negative if the faces point inward.
double enclosed_volume(const aiMesh& mesh) {
  double six_v = 0.0;
  for (unsigned int f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    const aiVector3D& a = mesh.mVertices[face.mIndices[0]];
    const aiVector3D& b = mesh.mVertices[face.mIndices[1]];
    const aiVector3D& c = mesh.mVertices[face.mIndices[2]];
    const aiVector3D bxc = b ^ c;           // cross product
    six_v += static_cast<double>(a * bxc);  // dot product
  }
  return six_v / 6.0;
}

void expect_bounds(const aiMesh& mesh, const aiVector3D& lo, const aiVector3D& hi) {
  aiVector3D min = mesh.mVertices[0], max = mesh.mVertices[0];
  for (unsigned int i = 1; i < mesh.mNumVertices; ++i) {
    const aiVector3D& v = mesh.mVertices[i];
    min = aiVector3D(std::min(min.x, v.x), std::min(min.y, v.y), std::min(min.z, v.z));
    max = aiVector3D(std::max(max.x, v.x), std::max(max.y, v.y), std::max(max.z, v.z));
  }
  // Integers in mm: exact in float.
  EXPECT_EQ(min, lo);
  EXPECT_EQ(max, hi);
}

// Right-angled tetrahedron with legs 20, 30 and 40 mm along x, y and z, faces outward.
constexpr const char* kTetrahedronStl = R"(solid tetrahedron
  facet normal 0 0 -1
    outer loop
      vertex 0 0 0
      vertex 0 30 0
      vertex 20 0 0
    endloop
  endfacet
  facet normal 0 -1 0
    outer loop
      vertex 0 0 0
      vertex 20 0 0
      vertex 0 0 40
    endloop
  endfacet
  facet normal -1 0 0
    outer loop
      vertex 0 0 0
      vertex 0 0 40
      vertex 0 30 0
    endloop
  endfacet
  facet normal 0.7682212795973759 0.5121475197315839 0.3841106397986879
    outer loop
      vertex 20 0 0
      vertex 0 30 0
      vertex 0 0 40
    endloop
  endfacet
endsolid tetrahedron
)";

// Square pyramid, base 10 x 10 mm (one quad), apex 8 mm above the base centre.
constexpr const char* kPyramidObj = R"(# square pyramid, mm
o pyramid
v 0 0 0
v 10 0 0
v 10 10 0
v 0 10 0
v 5 5 8
f 1 4 3 2
f 1 2 5
f 2 3 5
f 3 4 5
f 4 1 5
)";

// Writes `text` to `name` in a fresh TempDir, imports it with kImportFlags, expects a complete
// scene of one mesh and hands that mesh to check(mesh); then expects the directory gone. A
// fatal failure in check skips that last expectation, as it would inline in the test.
template <class Check>
void import_single_mesh(const char* name, const char* text, Check&& check) {
  fs::path dir_path;
  {
    TempDir dir;
    dir_path = dir.path();
    const fs::path file = dir.path() / name;
    write_file(file, text);

    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(file.string(), kImportFlags);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    EXPECT_EQ(scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE, 0u);
    ASSERT_EQ(scene->mNumMeshes, 1u);
    ASSERT_NO_FATAL_FAILURE(check(*scene->mMeshes[0]));
  }
  EXPECT_FALSE(fs::exists(dir_path)) << "temporary directory left behind";
}

TEST(SmokeAssimp, ImportsAsciiStlTetrahedron) {
  import_single_mesh("tetrahedron.stl", kTetrahedronStl, [](const aiMesh& mesh) {
    EXPECT_EQ(mesh.mNumFaces, 4u);
    // STL stores three corners per facet (12 here); joining leaves the 4 distinct points.
    EXPECT_EQ(mesh.mNumVertices, 4u);
    EXPECT_FALSE(mesh.HasNormals());
    EXPECT_EQ(primitive_types(mesh), static_cast<unsigned int>(aiPrimitiveType_TRIANGLE));
    for (unsigned int f = 0; f < mesh.mNumFaces; ++f) ASSERT_EQ(mesh.mFaces[f].mNumIndices, 3u);
    expect_bounds(mesh, aiVector3D(0, 0, 0), aiVector3D(20, 30, 40));
    // 20 * 30 * 40 / 6 = 4000 mm^3; positive: the winding survived the import.
    EXPECT_NEAR(enclosed_volume(mesh), 4000.0, 1e-9);
  });
}

TEST(SmokeAssimp, StlCornersStaySeparateWhenNormalsAreKept) {
  // Pins the pitfall behind kImportFlags: without aiProcess_DropNormals nothing is joined.
  TempDir dir;
  const fs::path file = dir.path() / "tetrahedron.stl";
  write_file(file, kTetrahedronStl);
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumMeshes, 1u);
  EXPECT_TRUE(scene->mMeshes[0]->HasNormals());
  EXPECT_EQ(scene->mMeshes[0]->mNumVertices, 12u);
  EXPECT_NEAR(enclosed_volume(*scene->mMeshes[0]), 4000.0, 1e-9);
}

TEST(SmokeAssimp, ImportsObjPyramidAndTriangulatesItsQuad) {
  import_single_mesh("pyramid.obj", kPyramidObj, [](const aiMesh& mesh) {
    // One quad split in two plus four triangles; five distinct points.
    EXPECT_EQ(mesh.mNumFaces, 6u);
    EXPECT_EQ(mesh.mNumVertices, 5u);
    EXPECT_EQ(primitive_types(mesh), static_cast<unsigned int>(aiPrimitiveType_TRIANGLE));
    EXPECT_NE(mesh.mPrimitiveTypes & aiPrimitiveType_NGONEncodingFlag, 0u);  // the quad was split
    for (unsigned int f = 0; f < mesh.mNumFaces; ++f) ASSERT_EQ(mesh.mFaces[f].mNumIndices, 3u);
    expect_bounds(mesh, aiVector3D(0, 0, 0), aiVector3D(10, 10, 8));
    // Base 100 mm^2 times height 8 mm over 3.
    EXPECT_NEAR(enclosed_volume(mesh), 800.0 / 3.0, 1e-9);
  });
}

TEST(SmokeAssimp, MissingFileIsReportedNotThrown) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      (fs::temp_directory_path() / "quell_no_such_mesh.stl").string(), kImportFlags);
  EXPECT_EQ(scene, nullptr);
  EXPECT_STRNE(importer.GetErrorString(), "");
}

}  // namespace
