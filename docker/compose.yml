services:
  bartop:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    environment:
      MUJOCO_GL: egl
    ports:
      - "127.0.0.1:8000:8000"   # loopback only on the host; put a TLS proxy in front to expose it
    volumes:
      - bartop-data:/data
volumes:
  bartop-data:
