"""The attendant served to a browser and to Foxglove: the operator page, the robot's screen, a REST API.

One job per module:

- :mod:`~attendant.serve.controls`: the requests of the pages and the API (stop, pause, target,
  the screen's requests), thread-safe, each logged with its time;
- :mod:`~attendant.serve.access`: who may control (a token when bound off the loopback);
- :mod:`~attendant.serve.retreat`: the screen's "go away": back off to a respectful distance;
- :mod:`~attendant.serve.loop`: what the web side reads from a loop (its frames, the
  :class:`~attendant.serve.loop.ServedLoop` protocol) and what both loops share;
- :mod:`~attendant.serve.runner`: the closed loop (simulator and attendant) in a thread;
- :mod:`~attendant.serve.ros2_loop`: the attendant's ROS 2 node in a thread, served
  (``attendant serve --ros2``; the ``ros2`` extra);
- :mod:`~attendant.serve.snapshot`: the JSON state the pages and ``GET /api/state`` show;
- :mod:`~attendant.serve.operations`: a control request checked and applied (REST and websocket);
- :mod:`~attendant.serve.app`: the web application (pages, REST, websocket);
- :mod:`~attendant.serve.server`: uvicorn in the foreground or in a background thread;
- :mod:`~attendant.serve.foxglove_live`: the Foxglove WebSocket live view and its MCAP recording;
- :mod:`~attendant.serve.foxglove_client`: a scripted Foxglove WebSocket client (bench, tests);
- :mod:`~attendant.serve.layout`: the shipped Foxglove layout, made with ``foxglove.layouts``;
- :mod:`~attendant.serve.service`: all of it put together (the command, the tests, the bench);
- :mod:`~attendant.serve.bench`: the speed targets measured (``attendant bench serve``);
- :mod:`~attendant.serve.bench_ros2`: the software stop beside the node timed over DDS
  (``attendant bench serve --ros2``).

The pages and the Foxglove layout are package data under ``serve/static/``. Install the
``serve`` extra (Starlette, uvicorn, websockets, foxglove-sdk).
"""
