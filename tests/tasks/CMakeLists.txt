# The task suite: task files, expressions, layouts, observations (no physics), and the
# scripted experts on the MuJoCo backend (skipped until that plugin is built).
demogen_add_test(tasks_expression_test SOURCES expression_test.cc LINK demogen::tasks)
demogen_add_test(tasks_suite_test SOURCES task_suite_test.cc LINK demogen::tasks)
demogen_add_test(tasks_env_test SOURCES task_env_test.cc LINK demogen::tasks)
demogen_add_test(tasks_expert_mujoco_test SOURCES expert_mujoco_test.cc LINK demogen::tasks)
if(TARGET simulator-mujoco)
  add_dependencies(tasks_expert_mujoco_test simulator-mujoco)
endif()
