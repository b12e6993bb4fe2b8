# The two commands of the README:
#   make demo   builds every example into examples/build/ and lists what it wrote
#   make test   runs the whole test suite (what CI runs)
# Both set up everything first (scripts/setup.sh: Debian packages, .venv).

VENV ?= .venv
SETUP := $(VENV)/.matc-setup
MATC := $(abspath $(VENV))/bin/matc

.PHONY: setup demo test bench lint clean

setup: $(SETUP)

$(SETUP): pyproject.toml scripts/setup.sh
	VENV=$(VENV) bash scripts/setup.sh

demo: $(SETUP)
	$(MAKE) -C examples MATC=$(MATC)
	@echo "Built:" && find examples/build -type f | sort

# The targets that render through wgpu (Vulkan lavapipe) run in processes of
# their own, one per module: in one process with the moderngl (GL llvmpipe)
# tests the GL contexts stopped creating programs late in the run, and the wgsl
# module's random materials stalled after the vulkan module's draws (each passes
# alone; the shared state is not isolated yet: see the session note).
WGPU_TESTS := tests/test_target_vulkan.py tests/test_target_wgsl.py tests/test_target_hlsl.py \
	tests/test_custom_functions_vulkan.py tests/test_custom_functions_wgsl.py \
	tests/test_custom_functions_hlsl.py tests/test_pbr_output_wgpu.py tests/test_noise_wgpu.py

test: $(SETUP)
	$(VENV)/bin/python -m pytest $(addprefix --ignore=,$(WGPU_TESTS))
	for module in $(WGPU_TESTS); do $(VENV)/bin/python -m pytest $$module || exit 1; done

# issue 15's scene shaders, WGSL and HLSL (make expands the list when a recipe runs)
WGPU_TESTS += tests/test_scene_shaders_wgpu.py
# the texture options on WebGPU, WGSL and HLSL (T)
WGPU_TESTS += tests/test_texture_options_wgpu.py
# issue 14's image-based light and issue 15's textured scenes, drawn by wgpu (B)
WGPU_TESTS += tests/test_ibl_shaders_wgpu.py

bench: $(SETUP)
	$(VENV)/bin/python bench/compile.py

lint: $(SETUP)
	$(VENV)/bin/ruff check compiler lsp tests bench scripts
	$(VENV)/bin/ruff format --check compiler lsp tests bench scripts
	$(VENV)/bin/mypy

clean:
	rm -rf examples/build
