// Smoke test: FCL 0.7 links and its shape-shape and mesh-shape queries work.
//
// Units: m. FCL shapes are centred on their origin; a cylinder's axis is its local z.
// The tool stand-in is a cylinder of radius 5 mm and height 50 mm; the obstacle a box of
// 20 x 40 x 60 mm centred on the world origin, so its faces are at x = +-0.01, y = +-0.02,
// z = +-0.03.
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

namespace {

constexpr double kRadius = 0.005;                           // m, cylinder
constexpr double kHeight = 0.05;                            // m, cylinder, along its local z
constexpr double kBoxX = 0.02, kBoxY = 0.04, kBoxZ = 0.06;  // m, box side lengths

// FCL distance between two convex primitives (other than the sphere pairs it solves in closed
// form) runs GJK through libccd, which stops once an iteration improves the distance by less
// than DistanceRequest::distance_tolerance. That tolerance is ABSOLUTE, in the model's length
// unit, and defaults to 1e-6 (here 1 um). Measured on this set-up with the default:
// 1.4e-7 m too long for a flat side 15 mm from a box face (9e-6 relative) and 2.3e-6 m too
// long for the curved side 5 mm from a box edge (5e-4 relative), 7.8e-6 m for the tilted case
// below (2e-3 relative). With 1e-9 m the errors drop to 1.3e-12 m, 2.1e-10 m and 1.9e-10 m
// (4e-8 relative at worst), so the tests below ask for 1e-9 m and check to 1e-6 relative.
// GJK works on points of the Minkowski difference, so it can only overestimate.
constexpr double kGjkTolerance = 1e-9;  // m
constexpr double kRelTol = 1e-6;

fcl::Transform3d translation(double x, double y, double z) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = fcl::Vector3d(x, y, z);
  return tf;
}

double distance_between(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.distance_tolerance = kGjkTolerance;
  fcl::DistanceResultd result;
  return fcl::distance(&a, &b, request, result);
}

bool collide(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b,
             fcl::CollisionResultd* out = nullptr) {
  fcl::CollisionRequestd request;
  request.enable_contact = true;
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  if (out != nullptr) *out = result;
  return result.isCollision();
}

void expect_distance_close(double got, double hand, const char* what) {
  // GJK overestimates (see kGjkTolerance); allow one ulp-scale below for rounding.
  EXPECT_GE(got, hand * (1.0 - 1e-12)) << what;
  EXPECT_LE(got, hand * (1.0 + kRelTol)) << what;
}

class SmokeFcl : public ::testing::Test {
 protected:
  std::shared_ptr<fcl::Cylinderd> cylinder_ = std::make_shared<fcl::Cylinderd>(kRadius, kHeight);
  std::shared_ptr<fcl::Boxd> box_ = std::make_shared<fcl::Boxd>(kBoxX, kBoxY, kBoxZ);
  fcl::CollisionObjectd box_object_{box_, fcl::Transform3d::Identity()};
};

TEST_F(SmokeFcl, ShapesKeepTheirDimensions) {
  EXPECT_EQ(cylinder_->radius, kRadius);
  EXPECT_EQ(cylinder_->lz, kHeight);
  EXPECT_EQ(box_->side, fcl::Vector3d(kBoxX, kBoxY, kBoxZ));
  EXPECT_NEAR(cylinder_->computeVolume(), M_PI * kRadius * kRadius * kHeight, 1e-18);
}

TEST_F(SmokeFcl, CylinderOverlappingTheBoxCollides) {
  // Axis at x = 0.014: the side reaches x = 0.009, 1 mm into the face at x = 0.01.
  fcl::CollisionObjectd cyl(cylinder_, translation(0.014, 0.0, 0.0));
  fcl::CollisionResultd result;
  ASSERT_TRUE(collide(cyl, box_object_, &result));
  ASSERT_GE(result.numContacts(), 1u);
  // The contact normal found by libccd's MPR points along x (either sign, by convention).
  const fcl::Contactd& contact = result.getContact(0);
  EXPECT_NEAR(std::abs(contact.normal.x()), 1.0, 1e-6);
  // Penetration by hand: 1 mm. libccd's MPR depth is iterative (measured 2e-9 m short here);
  // 1e-7 m leaves a margin of 50 for other builds of libccd.
  EXPECT_NEAR(contact.penetration_depth, 0.001, 1e-7);
}

TEST_F(SmokeFcl, CylinderBesideTheBoxDoesNotCollideAndDistanceMatchesHand) {
  // Axis at x = 0.03: side at x = 0.025, box face at x = 0.01 -> 0.015 m (flat side to face).
  fcl::CollisionObjectd beside(cylinder_, translation(0.03, 0.001, 0.002));
  EXPECT_FALSE(collide(beside, box_object_));
  expect_distance_close(distance_between(beside, box_object_), 0.015, "side to face");

  // Above: the end cap is at z = 0.07 - 0.025 = 0.045, box top at z = 0.03 -> 0.015 m.
  fcl::CollisionObjectd above(cylinder_, translation(0.001, 0.002, 0.07));
  EXPECT_FALSE(collide(above, box_object_));
  expect_distance_close(distance_between(above, box_object_), 0.015, "cap to top face");

  // Off the vertical edge x = 0.01, y = 0.02: the axis is 6 mm and 8 mm away in x and y, i.e.
  // 10 mm from the edge; minus the 5 mm radius -> 0.005 m, reached on the curved side.
  fcl::CollisionObjectd off_edge(cylinder_, translation(0.016, 0.028, 0.0));
  EXPECT_FALSE(collide(off_edge, box_object_));
  expect_distance_close(distance_between(off_edge, box_object_), 0.005, "curved side to edge");

  // Tilted: axis along world x (rotation by pi/2 about y), centre at z = 0.04: the curved side
  // is at z = 0.035, the box top at z = 0.03 -> 0.005 m.
  fcl::Transform3d tilted_tf = translation(0.0, 0.0, 0.04);
  tilted_tf.linear() = Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  fcl::CollisionObjectd tilted(cylinder_, tilted_tf);
  EXPECT_FALSE(collide(tilted, box_object_));
  expect_distance_close(distance_between(tilted, box_object_), 0.005, "tilted side to top face");
}

// The same 20 x 40 x 60 mm box as 8 vertices and 12 outward-facing triangles.
std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> box_mesh() {
  const double hx = kBoxX / 2, hy = kBoxY / 2, hz = kBoxZ / 2;
  const std::vector<fcl::Vector3d> v = {
      {-hx, -hy, -hz}, {hx, -hy, -hz}, {hx, hy, -hz}, {-hx, hy, -hz},
      {-hx, -hy, hz},  {hx, -hy, hz},  {hx, hy, hz},  {-hx, hy, hz},
  };
  const std::vector<fcl::Triangle> t = {
      {0, 2, 1}, {0, 3, 2},  // z = -hz
      {4, 5, 6}, {4, 6, 7},  // z = +hz
      {0, 1, 5}, {0, 5, 4},  // y = -hy
      {2, 3, 7}, {2, 7, 6},  // y = +hy
      {1, 2, 6}, {1, 6, 5},  // x = +hx
      {0, 4, 7}, {0, 7, 3},  // x = -hx
  };
  auto mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  EXPECT_EQ(mesh->beginModel(), fcl::BVH_OK);
  EXPECT_EQ(mesh->addSubModel(v, t), fcl::BVH_OK);
  EXPECT_EQ(mesh->endModel(), fcl::BVH_OK);
  return mesh;
}

TEST(SmokeFclMesh, BoxMeshAgainstSphere) {
  const auto mesh = box_mesh();
  EXPECT_EQ(mesh->num_vertices, 8);
  EXPECT_EQ(mesh->num_tris, 12);
  EXPECT_EQ(mesh->getModelType(), fcl::BVH_MODEL_TRIANGLES);
  // Volume from the closed triangle surface (divergence theorem): only right if every
  // triangle faces outward.
  EXPECT_NEAR(mesh->computeVolume(), kBoxX * kBoxY * kBoxZ, 1e-18);

  const fcl::CollisionObjectd mesh_object(mesh, fcl::Transform3d::Identity());
  const auto sphere = std::make_shared<fcl::Sphered>(0.004);  // m

  // Centre 2 mm outside the face x = 0.01: the 4 mm sphere reaches 2 mm into the box.
  const fcl::CollisionObjectd touching(sphere, translation(0.012, 0.003, -0.005));
  EXPECT_TRUE(collide(touching, mesh_object));

  // Centre 10 mm outside the face y = 0.02 -> 6 mm gap. Sphere-triangle distance is closed
  // form in FCL, so this one is tight.
  const fcl::CollisionObjectd apart(sphere, translation(0.001, 0.03, 0.004));
  EXPECT_FALSE(collide(apart, mesh_object));
  EXPECT_NEAR(distance_between(apart, mesh_object), 0.006, 1e-12);

  // A mesh is a triangle soup, not a solid: a sphere wholly inside the box touches no
  // triangle and FCL reports NO collision. (Shape Box would report one.) Code that needs
  // "inside" must test it separately.
  const fcl::CollisionObjectd inside(sphere, translation(0.0, 0.0, 0.0));
  EXPECT_FALSE(collide(inside, mesh_object));
  const fcl::CollisionObjectd box_shape(std::make_shared<fcl::Boxd>(kBoxX, kBoxY, kBoxZ),
                                        fcl::Transform3d::Identity());
  EXPECT_TRUE(collide(inside, box_shape));
}

}  // namespace
