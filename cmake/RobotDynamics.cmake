# add_robot_dynamics(): defined with the code generator.
