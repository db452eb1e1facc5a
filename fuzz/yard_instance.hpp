// The planned example site (tests/data/yard.json), embedded for the fuzz targets.
#pragma once

namespace headstart::fuzz {

inline constexpr const char* kYardInstance = R"json({
  "format": "headstart-instance",
  "version": 1,
  "name": "yard",
  "agents": [
    {
      "id": "excavator",
      "radius": 1.5,
      "speed": 0.6,
      "start": [3.0,3.0]
    },
    {
      "id": "rover",
      "radius": 0.5,
      "speed": 1.4,
      "start": [37.0,3.0]
    },
    {
      "id": "drone-cart",
      "radius": 0.5,
      "speed": 1.0,
      "start": [3.0,27.0]
    }
  ],
  "obstacles": [
    {
      "id": "hall",
      "kind": "building",
      "polygon": [[12.0,8.0],[24.0,8.0],[24.0,18.0],[12.0,18.0]]
    },
    {
      "id": "gravel",
      "kind": "stockpile",
      "polygon": [[30.0,20.0],[34.0,19.0],[36.0,23.0],[32.0,26.0],[29.0,24.0]]
    }
  ],
  "order": [
    {
      "after": "pour-footing",
      "before": "dig-footing",
      "wait": 5.0
    },
    {
      "after": "pour-footing",
      "before": "deliver-rebar",
      "wait": 0.0
    },
    {
      "after": "inspect",
      "before": "pour-footing",
      "wait": 10.0
    }
  ],
  "provenance": {},
  "site": {
    "height": 30.0,
    "width": 40.0
  },
  "tasks": [
    {
      "deadline": 120.0,
      "durations": [30.0,null,null],
      "id": "dig-footing",
      "location": [8.0,12.0],
      "release": 0.0
    },
    {
      "deadline": 90.0,
      "durations": [null,10.0,12.0],
      "id": "survey-north",
      "location": [18.0,24.0],
      "release": 0.0
    },
    {
      "deadline": 200.0,
      "durations": [25.0,40.0,null],
      "id": "pour-footing",
      "location": [8.0,14.0],
      "release": 20.0
    },
    {
      "deadline": 150.0,
      "durations": [15.0,8.0,9.0],
      "id": "deliver-rebar",
      "location": [28.0,6.0],
      "release": 10.0
    },
    {
      "deadline": 250.0,
      "durations": [null,5.0,6.0],
      "id": "inspect",
      "location": [38.0,28.0],
      "release": 0.0
    }
  ],
  "travel": {
    "agent_footprint": [0,1,1],
    "footprints": [
      {
        "radius": 1.5,
        "task_distances": [
          [0.0,16.29395,2.0,23.061866,36.426423],
          [16.29395,0.0,14.483481,22.06716,20.458689],
          [2.0,14.483481,0.0,24.872336,34.615954],
          [23.061866,22.06716,24.872336,0.0,24.55214],
          [36.426423,20.458689,34.615954,24.55214,0.0]
        ]
      },
      {
        "radius": 0.5,
        "task_distances": [
          [0.0,15.829225,2.0,22.146851,35.449406],
          [15.829225,0.0,14.180361,21.394932,20.396078],
          [2.0,14.180361,0.0,23.795715,33.800542],
          [22.146851,21.394932,23.795715,0.0,24.234335],
          [35.449406,20.396078,33.800542,24.234335,0.0]
        ]
      }
    ],
    "paths": [
      {
        "footprint": 0,
        "from_task": "dig-footing",
        "to_task": "survey-north",
        "via": [[10.587031,18.585271],[10.91856,19.08144]]
      },
      {
        "footprint": 0,
        "from_task": "dig-footing",
        "to_task": "deliver-rebar",
        "via": [[10.587031,7.414729],[10.91856,6.91856],[11.414729,6.587031],[12.0,6.470613]]
      },
      {
        "footprint": 0,
        "from_task": "dig-footing",
        "to_task": "inspect",
        "via": [[10.587031,18.585271],[10.91856,19.08144],[11.414729,19.412969],[31.577159,27.469772],[32.042434,27.528798]]
      },
      {
        "footprint": 0,
        "from_task": "survey-north",
        "to_task": "pour-footing",
        "via": [[10.91856,19.08144],[10.587031,18.585271]]
      },
      {
        "footprint": 0,
        "from_task": "survey-north",
        "to_task": "deliver-rebar",
        "via": [[25.08144,19.08144],[25.412969,18.585271]]
      },
      {
        "footprint": 0,
        "from_task": "survey-north",
        "to_task": "inspect",
        "via": [[31.577159,27.469772],[32.042434,27.528798]]
      },
      {
        "footprint": 0,
        "from_task": "pour-footing",
        "to_task": "deliver-rebar",
        "via": [[10.587031,7.414729],[10.91856,6.91856],[11.414729,6.587031],[12.0,6.470613]]
      },
      {
        "footprint": 0,
        "from_task": "pour-footing",
        "to_task": "inspect",
        "via": [[10.587031,18.585271],[10.91856,19.08144],[11.414729,19.412969],[31.577159,27.469772],[32.042434,27.528798]]
      },
      {
        "footprint": 0,
        "from_task": "deliver-rebar",
        "to_task": "inspect",
        "via": [[35.367925,18.316037],[37.367925,22.316037],[37.519124,22.823123]]
      },
      {
        "footprint": 0,
        "from_agent": "excavator",
        "to_task": "survey-north",
        "via": [[10.587031,18.585271],[10.91856,19.08144]]
      },
      {
        "footprint": 0,
        "from_agent": "excavator",
        "to_task": "inspect",
        "via": [[10.587031,18.585271],[10.91856,19.08144],[11.414729,19.412969],[31.577159,27.469772],[32.042434,27.528798]]
      },
      {
        "footprint": 1,
        "from_task": "dig-footing",
        "to_task": "survey-north",
        "via": [[11.52901,18.19509],[11.63952,18.36048]]
      },
      {
        "footprint": 1,
        "from_task": "dig-footing",
        "to_task": "deliver-rebar",
        "via": [[11.63952,7.63952],[11.80491,7.52901],[12.0,7.490204]]
      },
      {
        "footprint": 1,
        "from_task": "dig-footing",
        "to_task": "inspect",
        "via": [[11.52901,18.19509],[11.63952,18.36048],[11.80491,18.47099],[31.859053,26.489924]]
      },
      {
        "footprint": 1,
        "from_task": "survey-north",
        "to_task": "pour-footing",
        "via": [[11.63952,18.36048]]
      },
      {
        "footprint": 1,
        "from_task": "survey-north",
        "to_task": "deliver-rebar",
        "via": [[24.36048,18.36048],[24.47099,18.19509]]
      },
      {
        "footprint": 1,
        "from_task": "pour-footing",
        "to_task": "deliver-rebar",
        "via": [[11.52901,7.80491],[11.63952,7.63952],[11.80491,7.52901],[12.0,7.490204]]
      },
      {
        "footprint": 1,
        "from_task": "pour-footing",
        "to_task": "inspect",
        "via": [[11.63952,18.36048],[11.80491,18.47099],[31.859053,26.489924]]
      },
      {
        "footprint": 1,
        "from_task": "deliver-rebar",
        "to_task": "inspect",
        "via": [[34.455975,18.772012],[36.455975,22.772012],[36.506375,22.941041]]
      },
      {
        "footprint": 1,
        "from_agent": "rover",
        "to_task": "dig-footing",
        "via": [[12.0,7.490204],[11.80491,7.52901],[11.63952,7.63952]]
      },
      {
        "footprint": 1,
        "from_agent": "rover",
        "to_task": "survey-north",
        "via": [[24.36048,18.36048]]
      },
      {
        "footprint": 1,
        "from_agent": "rover",
        "to_task": "pour-footing",
        "via": [[12.0,7.490204],[11.80491,7.52901],[11.63952,7.63952],[11.52901,7.80491]]
      },
      {
        "footprint": 1,
        "from_agent": "drone-cart",
        "to_task": "deliver-rebar",
        "via": [[24.19509,18.47099],[24.36048,18.36048],[24.47099,18.19509]]
      }
    ],
    "paths_stored": true,
    "planner": "visibility",
    "planner_seed": 0,
    "start_distances": [
      [10.29563,26.552634,12.083046,25.179357,46.685108],
      [31.477642,28.392837,33.126506,9.486833,25.019992],
      [15.811388,15.297059,13.928388,35.940054,35.014283]
    ]
  }
}
)json";

}  // namespace headstart::fuzz
