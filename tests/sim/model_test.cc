// The robot model: MJCF and URDF describe the same robot (names, axes, limits, tips).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "legi/common/rng.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/sim/world.h"
#include "test_util.h"

namespace legi::sim {
namespace {

class RobotModel : public ::testing::Test {
 protected:
  void SetUp() override {
    char err[1000] = "";
    std::string path = test::Source("models/weaver/weaver.xml");
    m_ = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
    ASSERT_NE(m_, nullptr) << err;
    d_ = mj_makeData(m_);
  }
  void TearDown() override {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
};

TEST_F(RobotModel, ThirtyHingesThirtyActuatorsCameraAndStance) {
  int hinges = 0;
  for (int j = 0; j < m_->njnt; ++j) hinges += m_->jnt_type[j] == mjJNT_HINGE;
  EXPECT_EQ(hinges, 30);
  EXPECT_EQ(m_->nu, 30);
  RobotIndex idx = RobotIndex::Lookup(m_);  // throws with the missing name
  EXPECT_GE(idx.camera, 0);
  EXPECT_GE(idx.stance_key, 0);
  // the actuators are torque motors limited to the stall torque
  for (int a = 0; a < m_->nu; ++a) {
    EXPECT_DOUBLE_EQ(m_->actuator_ctrlrange[2 * a + 1], 8.4);
    EXPECT_EQ(m_->actuator_trntype[a], mjTRN_JOINT);
  }
  // the camera has the D435's vertical field of view
  EXPECT_DOUBLE_EQ(m_->cam_fovy[idx.camera], 58.0);
}

TEST_F(RobotModel, MassAsRobotMd) {
  double total = 0;
  for (int b = 1; b < m_->nbody; ++b) total += m_->body_mass[b];
  EXPECT_NEAR(total, 13.37, 0.05);  // kilogram: body 6.0 + 6 legs x 1.228
  auto kin = kinematics::RobotKinematics::FromUrdf(test::Source("models/weaver/weaver.urdf"));
  EXPECT_NEAR(kin.total_mass_kg(), total, 1e-6);
}

TEST_F(RobotModel, UrdfAgreesOnNamesAxesLimitsAndTips) {
  auto kin = kinematics::RobotKinematics::FromUrdf(test::Source("models/weaver/weaver.urdf"));
  RobotIndex idx = RobotIndex::Lookup(m_);
  Rng rng(7);
  for (int sample = 0; sample < 200; ++sample) {
    // a random configuration within the limits, torso at the origin
    mj_resetData(m_, d_);
    for (int k = 0; k < kJoints; ++k) {
      const auto& cj = kin.leg(LegOf(k)).joints()[JointType(k)];
      d_->qpos[idx.qpos[k]] = rng.Uniform(cj.lower, cj.upper);
    }
    d_->qpos[idx.root_qpos + 2] = 0;
    mj_kinematics(m_, d_);
    for (int l = 0; l < 6; ++l) {
      const auto& chain = kin.leg(l);
      kinematics::LegVector q;
      for (int j = 0; j < kJointsPerLeg; ++j) q[j] = d_->qpos[idx.qpos[JointIndex(l, j)]];
      kinematics::LegFrames f = chain.Frames(q);
      Eigen::Vector3d tip_mj(d_->site_xpos + 3 * idx.tip_site[l]);
      ASSERT_LT((f.tip.translation() - tip_mj).norm(), 1e-3) << chain.leg() << " sample " << sample;
      for (int j = 0; j < kJointsPerLeg; ++j) {
        int jid = idx.joint[JointIndex(l, j)];
        const auto& cj = chain.joints()[j];
        // same name, limits and axis direction in the body frame
        ASSERT_EQ(cj.name, mj_id2name(m_, mjOBJ_JOINT, jid));
        ASSERT_DOUBLE_EQ(cj.lower, m_->jnt_range[2 * jid]);
        ASSERT_DOUBLE_EQ(cj.upper, m_->jnt_range[2 * jid + 1]);
        Eigen::Vector3d axis_urdf = f.joint[j].linear() * cj.axis;
        Eigen::Vector3d axis_mj(d_->xaxis + 3 * jid);
        ASSERT_LT((axis_urdf - axis_mj).norm(), 1e-6) << cj.name;
        Eigen::Vector3d anchor_mj(d_->xanchor + 3 * jid);
        ASSERT_LT((f.joint[j].translation() - anchor_mj).norm(), 1e-3) << cj.name;
      }
    }
  }
}

TEST_F(RobotModel, StanceKeyframePutsTipsOnTheFloorWithTarsusVertical) {
  RobotIndex idx = RobotIndex::Lookup(m_);
  mj_resetDataKeyframe(m_, d_, idx.stance_key);
  mj_kinematics(m_, d_);
  int foot = mj_name2id(m_, mjOBJ_GEOM, "AR_foot");
  double radius = m_->geom_size[3 * foot];
  for (int l = 0; l < 6; ++l) {
    const mjtNum* tip = d_->site_xpos + 3 * idx.tip_site[l];
    EXPECT_NEAR(tip[2], radius, 1e-6) << "tip " << l << " touches z = 0";
    const mjtNum* r = d_->site_xmat + 9 * idx.tip_site[l];
    EXPECT_NEAR(r[6], -1.0, 1e-6) << "tarsus x axis points down";  // x axis z component
  }
  // front tips beside the torso's front, not ahead of it (docs/robot.md)
  int torso = mj_name2id(m_, mjOBJ_GEOM, "torso");
  double front = m_->geom_size[3 * torso];
  EXPECT_LE(d_->site_xpos[3 * idx.tip_site[0]], front + 0.02);
  EXPECT_LE(m_->geom_size[3 * torso] * 2, 0.40);
  EXPECT_LE(m_->geom_size[3 * torso + 1] * 2, 0.26);
}

}  // namespace
}  // namespace legi::sim
