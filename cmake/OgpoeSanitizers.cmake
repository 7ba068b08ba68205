# OGPOE_SANITIZE=address,undefined (debug preset) or thread (tsan preset) applies to all targets.
if(OGPOE_SANITIZE)
  add_compile_options(-fsanitize=${OGPOE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${OGPOE_SANITIZE})
endif()
