# Headless bartop: MuJoCo renders offscreen through EGL on CPU mesa.
FROM python:3.11-slim-bookworm

ENV MUJOCO_GL=egl \
    PYTHONUNBUFFERED=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

RUN apt-get update \
 && apt-get install -y --no-install-recommends make libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri \
      libusb-1.0-0 \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /app
COPY pyproject.toml README.md ./
COPY robot robot
COPY behaviors behaviors
COPY console console
COPY server server
COPY static static
RUN pip install --no-cache-dir .

EXPOSE 8000
# Inside a container the API must listen beyond loopback; publish the port only to the host.
CMD ["bartop", "serve", "--host", "0.0.0.0", "--port", "8000", "--scene", "bench", "--data-dir", "/data"]
