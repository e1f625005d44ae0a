# End-to-end tests of the talkinghead command.
add_test(NAME app.cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:talkinghead>)
add_test(NAME app.corpus_check
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corpus_check_test.sh $<TARGET_FILE:talkinghead>)
set_tests_properties(app.cli app.corpus_check PROPERTIES TIMEOUT 900)
add_test(NAME app.tracking_cli
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tracking_cli_test.sh $<TARGET_FILE:talkinghead>
		 ${PROJECT_SOURCE_DIR}/fixtures/corpus)
set_tests_properties(app.tracking_cli PROPERTIES TIMEOUT 900)
add_test(NAME app.codebook_cli
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/codebook_cli_test.sh $<TARGET_FILE:talkinghead>
		 ${PROJECT_SOURCE_DIR}/fixtures/corpus)
set_tests_properties(app.codebook_cli PROPERTIES TIMEOUT 900)
add_test(NAME app.align_cli
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/align_cli_test.sh $<TARGET_FILE:talkinghead>
		 ${PROJECT_SOURCE_DIR}/fixtures/corpus)
set_tests_properties(app.align_cli PROPERTIES TIMEOUT 900)
add_test(NAME app.speech_cli
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/speech_cli_test.sh $<TARGET_FILE:talkinghead>
		 ${PROJECT_SOURCE_DIR}/fixtures/corpus)
set_tests_properties(app.speech_cli PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
add_test(NAME app.synth_cli
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/synth_cli_test.sh $<TARGET_FILE:talkinghead>
		 ${PROJECT_SOURCE_DIR}/fixtures/corpus)
set_tests_properties(app.synth_cli PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# corpus add end to end: phone-like MP4s made from committed fixture takes.
add_executable(take_to_mp4 take_to_mp4.cpp)
target_link_libraries(take_to_mp4 PRIVATE th::capture th::render th::platform)
target_include_directories(take_to_mp4 PRIVATE ${PROJECT_SOURCE_DIR})
th_warnings(take_to_mp4)
add_test(NAME app.corpus_add_cli
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corpus_add_cli_test.sh $<TARGET_FILE:talkinghead>
		 $<TARGET_FILE:take_to_mp4> ${PROJECT_SOURCE_DIR}/fixtures/corpus)
set_tests_properties(app.corpus_add_cli PROPERTIES TIMEOUT 900)
# record end to end on replayed takes, each take compared with its source.
add_executable(take_diff take_diff.cpp)
target_link_libraries(take_diff PRIVATE th::capture th::platform)
target_include_directories(take_diff PRIVATE ${PROJECT_SOURCE_DIR})
th_warnings(take_diff)
# The fake camera inside the real binary, by LD_PRELOAD (fake_camera_preload.cpp).
add_library(th_fake_camera_preload MODULE fake_camera_preload.cpp
	${PROJECT_SOURCE_DIR}/tests/capture/fake_v4l2_device.cpp
	${PROJECT_SOURCE_DIR}/capture/v4l2_device.cpp)
target_include_directories(th_fake_camera_preload PRIVATE ${PROJECT_SOURCE_DIR}
	${PROJECT_SOURCE_DIR}/tests/capture)
target_link_libraries(th_fake_camera_preload PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
	${CMAKE_DL_LIBS})
th_warnings(th_fake_camera_preload)
add_test(NAME app.record_cli
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record_cli_test.sh $<TARGET_FILE:talkinghead>
		 $<TARGET_FILE:take_diff> $<TARGET_FILE:th_fake_camera_preload>
		 $<TARGET_FILE:alsa_test_card>)
set_tests_properties(app.record_cli PROPERTIES TIMEOUT 300)
add_test(NAME app.hostile_cli
	 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hostile_cli_test.sh $<TARGET_FILE:talkinghead>
		 ${PROJECT_SOURCE_DIR}/fixtures/corpus)
set_tests_properties(app.hostile_cli PROPERTIES TIMEOUT 900)
