# media tests; they need the ffmpeg and ffprobe programs
legi_add_test(media_ffmpeg_writer_test SOURCES ffmpeg_writer_test.cc LIBS legi_media)
legi_add_test(media_trial_video_test SOURCES trial_video_test.cc LIBS legi_media legi_sensor)
