# scadas_speech: the voice on board. Recognition with PocketSphinx over a
# domain language model built here from the refiner's corpus, speech out with
# espeak-ng (docs/speech.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx sphinxbase)
pkg_check_modules(ESPEAK_NG REQUIRED IMPORTED_TARGET espeak-ng)
# Debian's sphinxbase.pc names /usr/include/sphinxbase, which the package does
# not ship (its headers are under the multiarch directory): only the include
# directories that exist are used, so no imported target here.
set(SCADAS_SPHINX_INCLUDES "")
foreach(dir ${POCKETSPHINX_INCLUDE_DIRS})
  if(EXISTS ${dir})
    list(APPEND SCADAS_SPHINX_INCLUDES ${dir})
  endif()
endforeach()
pkg_get_variable(SCADAS_POCKETSPHINX_MODELDIR pocketsphinx modeldir)
set(SCADAS_CMUDICT ${SCADAS_POCKETSPHINX_MODELDIR}/en-us/cmudict-en-us.dict)

# The domain model, generated at build time from what the refiner understands.
add_executable(make_domain_lm tools/make_domain_lm.cpp spoken_form.cpp)
target_include_directories(make_domain_lm PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(make_domain_lm PRIVATE scadas_warnings)
set(SCADAS_SPEECH_BUILT_DIR ${CMAKE_CURRENT_BINARY_DIR})
set(SCADAS_SPEECH_CORPUS ${PROJECT_SOURCE_DIR}/data/refiner/paraphrases.tsv)
add_custom_command(
  OUTPUT ${SCADAS_SPEECH_BUILT_DIR}/domain.lm ${SCADAS_SPEECH_BUILT_DIR}/domain.dic
  COMMAND make_domain_lm ${SCADAS_SPEECH_CORPUS} ${SCADAS_CMUDICT}
          ${SCADAS_SPEECH_BUILT_DIR}/domain.lm ${SCADAS_SPEECH_BUILT_DIR}/domain.dic
  DEPENDS make_domain_lm ${SCADAS_SPEECH_CORPUS}
  COMMENT "Building the speech domain language model from data/refiner/paraphrases.tsv")
add_custom_target(scadas_speech_domain_lm
  DEPENDS ${SCADAS_SPEECH_BUILT_DIR}/domain.lm ${SCADAS_SPEECH_BUILT_DIR}/domain.dic)

add_library(scadas_speech STATIC
  spoken_form.cpp
  pocketsphinx_recognizer.cpp
  espeak_synthesizer.cpp
  test_audio.cpp
)
add_dependencies(scadas_speech scadas_speech_domain_lm)
target_link_libraries(scadas_speech
  PUBLIC scadas_core
  PRIVATE ${POCKETSPHINX_LINK_LIBRARIES} PkgConfig::ESPEAK_NG scadas_warnings)
# SYSTEM: the C headers' warnings are theirs, not ours (-Werror).
target_include_directories(scadas_speech SYSTEM PRIVATE ${SCADAS_SPHINX_INCLUDES})
target_compile_definitions(scadas_speech PRIVATE
  SCADAS_POCKETSPHINX_MODELDIR="${SCADAS_POCKETSPHINX_MODELDIR}"
  SCADAS_SPEECH_BUILT_DIR="${SCADAS_SPEECH_BUILT_DIR}")
