# Broken on purpose: a floating base with no nominal pose (the URDF has no <tether:nominal>).
end_effector: head
