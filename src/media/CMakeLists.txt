add_library(legi_media STATIC ffmpeg_writer.cc trial_video.cc)
target_link_libraries(legi_media PUBLIC legi_sensor legi_sim mujoco::mujoco Eigen3::Eigen)
