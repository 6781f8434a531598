# The task suite: task files, expressions, layouts, observations (no physics), and the
# reduced scripted-expert checks on the MuJoCo and Bullet backends.
demogen_add_test(tasks_expression_test SOURCES expression_test.cc LINK demogen::tasks)
demogen_add_test(tasks_suite_test SOURCES task_suite_test.cc LINK demogen::tasks)
demogen_add_test(tasks_env_test SOURCES task_env_test.cc LINK demogen::tasks)
demogen_add_test(tasks_expert_mujoco_test SOURCES expert_mujoco_test.cc LINK demogen::tasks)
add_dependencies(tasks_expert_mujoco_test simulator-mujoco)
demogen_add_test(tasks_expert_bullet_test SOURCES expert_bullet_test.cc LINK demogen::tasks)
add_dependencies(tasks_expert_bullet_test simulator-bullet)
demogen_add_test(tasks_demo_judge_test SOURCES demo_judge_test.cc LINK demogen::tasks)
