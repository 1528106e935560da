//! Which joints the virtual constraints leave free where the stance closes a loop through the
//! ground: as many as the trunk cannot meet of the feet's rows, and the ones that can keep the
//! feet's distances (a hip for two feet side by side, a calf for two feet one behind the other).

use std::path::Path;

use gaitopt::problem::Problem;
use gaitopt::transcription::bezier_joints;

/// The joints domain `domain` of problem file `name` leaves free, by name.
fn free_joints(name: &str, domain: &str) -> Vec<String> {
    let problem = Problem::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name)).unwrap();
    let robot = problem.robot().unwrap();
    let gait = problem.gait();
    let d = gait.domains.iter().position(|x| x.name == domain).unwrap();
    let imposed = bezier_joints(&robot, gait, d);
    let joints = robot.map.joints();
    (0..joints.len()).filter(|j| !imposed.contains(j)).map(|j| robot.map.names()[joints[j].coord].clone()).collect()
}

#[test]
fn sagittal_all_leg_stances_free_the_calf_of_the_pair_that_lifts_first() {
    assert_eq!(free_joints("bg_2ms.json", "A"), ["rear_calf"]);
    assert_eq!(free_joints("pf_2ms.json", "A"), ["front_calf"]);
    assert!(free_joints("bg_2ms.json", "F").is_empty());
    assert!(free_joints("bg_2ms.json", "T").is_empty());
}

#[test]
fn two_feet_in_3d_free_one_joint_that_can_change_their_distance() {
    // Side by side: a calf or thigh moves a foot in its leg's plane, not towards the other foot.
    assert_eq!(free_joints("bg_3d_2ms.json", "F"), ["FR_hip_joint"]);
    assert_eq!(free_joints("bg_3d_2ms.json", "R"), ["RR_hip_joint"]);
    // Diagonal and one behind the other: the calf of the first foot to lift does.
    assert_eq!(free_joints("trot_2ms.json", "D1"), ["FR_calf_joint"]);
    assert_eq!(free_joints("pace_2ms.json", "D1"), ["FR_calf_joint"]);
    // One foot, or none: every joint follows its polynomial.
    assert!(free_joints("transverse_gallop_2ms.json", "RL").is_empty());
    assert!(free_joints("trot_2ms.json", "T1").is_empty());
}

#[test]
fn four_feet_in_3d_free_six_joints_spread_over_the_loops() {
    // 12 rows, a trunk of rank 6: six joints, three of the first leg to lift, two of the second,
    // and the hip that keeps the two front feet apart.
    let free = free_joints("bg_3d_2ms.json", "A");
    assert_eq!(free.len(), 6, "{free:?}");
    for joint in ["RR_calf_joint", "RR_thigh_joint", "RR_hip_joint", "RL_calf_joint"] {
        assert!(free.iter().any(|j| j == joint), "{joint} in {free:?}");
    }
    assert!(free.iter().any(|j| j == "FR_hip_joint" || j == "FL_hip_joint"), "{free:?}");
}
