# Tether profile of test/robots/panda_style/panda_style.urdf. Inferred: the fixed base, the arm
# joints panda_joint1 .. panda_joint7, no F/T sensor. The fingers (panda_finger_joint2 mimics
# panda_finger_joint1 in the URDF, which Tether does not read) are two more actuated joints, held
# open at their nominal.
end_effector: panda_hand_tcp
nominal:   # Franka's "ready" pose, the fingers half open
  joints: {panda_joint1: 0, panda_joint2: -0.785, panda_joint3: 0, panda_joint4: -2.356,
           panda_joint5: 0, panda_joint6: 1.571, panda_joint7: 0.785,
           panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
