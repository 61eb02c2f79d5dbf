# A movie with total control over the camera's trajectory (seed §4.1): a camera path through key frames
# (umbra-plan path), every frame rendered in one process with the sources loaded once (umbra-render --sequence,
# frames written as they are done), then the frames as a video by Debian's ffmpeg (H.264, yuv420p).
#   make -f pipelines/movie.mk VIEWS=... MESH=... KEYS='--key EX EY EZ TX TY TZ --key ...' OUT=...
# -j safe; `make -n` shows it. The sequence's report gives frames per second (render and in all).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
OUT ?= movie-out
VIEWS ?=
MESH ?=
FRAME ?=
KEYS ?=
UP ?= 0 0 1
FRAMES ?= 60
WIDTH ?= 1000
HEIGHT ?= 1000
FOCAL ?= 900
FPS ?= 24
RENDER_OPTIONS ?=
NAME ?= frame

.PHONY: all
all: $(OUT)/movie.mp4

$(OUT)/path.jsonl:
	@test -n "$(VIEWS)" -a -n "$(MESH)" -a -n "$(KEYS)" || \
	  { echo "movie.mk: set VIEWS, MESH and KEYS (the real views, the model, the key frames)" >&2; exit 1; }
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-plan path $(KEYS) --frames $(FRAMES) --up $(UP) --width $(WIDTH) --height $(HEIGHT) --focal $(FOCAL) \
	  --name $(NAME) -o $@

# The frames land in a scratch folder that becomes $(OUT)/frames only when all are done.
$(OUT)/sequence.jsonl: $(OUT)/path.jsonl
	rm -rf $(OUT)/frames.partial
	$(BIN)/tools/umbra-render --views $(VIEWS) --mesh $(MESH) $(if $(FRAME),--frame $(FRAME)) --new $< --sequence \
	  --out-dir $(OUT)/frames.partial $(RENDER_OPTIONS) > $@.tmp
	rm -rf $(OUT)/frames
	mv $(OUT)/frames.partial $(OUT)/frames
	mv $@.tmp $@
	@tail -1 $@ | jq -c '{frames: .sequence.frames, seconds: .sequence.seconds, frames_per_second: .sequence.frames_per_second}'

$(OUT)/movie.mp4: $(OUT)/sequence.jsonl
	ffmpeg -loglevel error -y -framerate $(FPS) -pattern_type glob -i '$(OUT)/frames/$(NAME)-*.png' \
	  -c:v libx264 -pix_fmt yuv420p -crf 20 -movflags +faststart $(OUT)/movie.partial.mp4
	mv $(OUT)/movie.partial.mp4 $@
